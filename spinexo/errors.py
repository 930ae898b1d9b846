"""The one exception type for errors a user can cause.

Every message names where the problem is: the file, the component and the field, so the CLI can
print it on one line without a traceback (see ``spinexo.cli``).
"""


class SpinexoError(Exception):
    """A user-caused error (bad file, bad parameter, bad signal name, malformed packet...).

    ``where`` is a short locator such as ``"default_sgp.toml: legs.stroke_mm[2]"``; the message
    reads ``"<where>: <problem>"``.
    """

    def __init__(self, problem: str, where: str | None = None):
        self.problem = problem
        self.where = where
        super().__init__(f"{where}: {problem}" if where else problem)

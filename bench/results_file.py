"""The one place the benchmark scripts write their figures: bench/RESULTS.md.

Every section starts with ``heading(title, details)`` (date, machine, Python, then the
script's own details) and is added with ``append(text)``, which also prints it.
"""

import datetime
import platform
from pathlib import Path

RESULTS = Path(__file__).with_name("RESULTS.md")


def heading(title: str, details: str) -> str:
    return (f"## {title} ({datetime.date.today().isoformat()}, {platform.machine()}, "
            f"{platform.python_implementation()} {platform.python_version()}, {details})")


def append(text: str) -> None:
    print(text)
    with RESULTS.open("a", encoding="utf-8") as handle:
        handle.write("\n" + text.strip("\n") + "\n")

"""``spinexo fmus build [NAME ...]``: build the FMUs (only those whose sources changed)."""

from spinexo.fmus.build import available, fmu_path


def register(subparsers) -> None:
    fmus = subparsers.add_parser("fmus", help="the simulated hardware FMUs (plant, torso, sensors)")
    actions = fmus.add_subparsers(dest="fmus_command", required=True, metavar="ACTION")
    build = actions.add_parser("build", help="build the FMUs into build/fmus/ (cached by a hash "
                               "of their sources)")
    build.add_argument("names", nargs="*", metavar="NAME",
                       help="FMUs to build (default: all of fmus/)")
    build.set_defaults(handler=_build)
    listing = actions.add_parser("list", help="list the FMUs and where they are built")
    listing.set_defaults(handler=_list)


def _build(args) -> int:
    for name in args.names or available():
        print(fmu_path(name))
    return 0


def _list(args) -> int:
    for name in available():
        print(name)
    return 0

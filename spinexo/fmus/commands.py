"""``spinexo fmus build [NAME ...] [--fmi 2|3|all]``: build the FMUs (only those whose sources
changed); ``spinexo fmus list``."""

from spinexo.fmus.build import available, fmu_path


def register(subparsers) -> None:
    fmus = subparsers.add_parser("fmus", help="the simulated hardware FMUs (plant, torso, sensors)")
    actions = fmus.add_subparsers(dest="fmus_command", required=True, metavar="ACTION")
    build = actions.add_parser("build", help="build the FMUs into build/fmus/ (cached by a hash "
                               "of their sources)")
    build.add_argument("names", nargs="*", metavar="NAME",
                       help="FMUs to build (default: all of fmus/)")
    build.add_argument("--fmi", choices=["2", "3", "all"], default="2",
                       help="FMI version to build (default 2; 3 gives <name>-fmi3.fmu)")
    build.set_defaults(handler=_build)
    listing = actions.add_parser("list", help="list the FMUs and where they are built")
    listing.set_defaults(handler=_list)


def _build(args) -> int:
    versions = (2, 3) if args.fmi == "all" else (int(args.fmi),)
    for name in args.names or available():
        for version in versions:
            print(fmu_path(name, version))
    return 0


def _list(args) -> int:
    for name in available():
        print(name)
    return 0

"""``python -m app.importers AIRCRAFT --airspeed-fps V --altitude-ft H``: print preset fields."""

import argparse
import pprint

from app.importers.jsbsim import import_jsbsim_aircraft


def main() -> None:
    """Print a JSBSim aircraft's imported fields as a dict to paste as a preset."""
    parser = argparse.ArgumentParser(description=main.__doc__)
    parser.add_argument("aircraft", help="a JSBSim aircraft name, or the path of its folder")
    parser.add_argument("--airspeed-fps", type=float, required=True, help="true airspeed, ft/s")
    parser.add_argument("--altitude-ft", type=float, required=True, help="altitude, ft")
    args = parser.parse_args()
    fields = import_jsbsim_aircraft(
        args.aircraft, airspeed_fps=args.airspeed_fps, altitude_ft=args.altitude_ft
    )
    rounded = {k: float(f"{v:.6g}") if isinstance(v, float) else v for k, v in fields.items()}
    pprint.pprint(rounded, sort_dicts=False, width=100)


if __name__ == "__main__":
    main()

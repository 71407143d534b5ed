"""Where each public name of ``part_templates`` lives (for lazy loading and name look-ups)."""

from __future__ import annotations

import importlib

EXPORTS = {
    "printer": ("Printer", "DEFAULT_PRINTER", "fits_bed"),
    "cam": ("ProfileCam",),
    "ellipse_cam": ("EllipseCam", "ellipse_profile"),
    "snail_cam": ("SnailCam", "snail_profile"),
    "double_cam": ("DoubleCam", "double_cam_profile"),
    "followers": ("FlatFollower", "HelicalFollower", "RollerFollower", "RockerLever",
                  "GuideBushing"),
    "crank_slider": ("CrankDisc", "ConnectingRod", "SliderBlock", "SliderGuide"),
    "quick_return": ("SlottedLever",),
    "gears": ("SpurGear", "BevelGear", "GearPair", "spur_pair", "bevel_pair",
              "balanced_shifts"),
    "pulleys": ("Pulley", "belt_length"),
    "axles": ("Axle", "Collar", "AxleCoupling", "CrankHandle"),
    "box": ("BoxWall", "AuxiliaryWall", "TopPlate", "Cutout", "box_panels", "split_panel"),
    "connectors": ("SlottedConnector",),
    "export": ("export_step", "export_stls", "export_3mf", "export_plates", "lay_flat",
               "footprint_fit", "pack_plates"),
    "checks": ("check_valid", "check_watertight", "check_fits_bed", "check_walls",
               "wall_thickness", "interference"),
}
MODULE_OF = {name: module for module, names in EXPORTS.items() for name in names}


def resolve(name: str):
    """The object called ``name`` in its ``part_templates`` module (imports it)."""
    if name not in MODULE_OF:
        raise AttributeError(f"part_templates has no template or function {name!r}; pick one "
                             f"of {sorted(MODULE_OF)}")
    return getattr(importlib.import_module(f"part_templates.{MODULE_OF[name]}"), name)

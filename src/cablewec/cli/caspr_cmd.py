"""``cablewec import caspr`` and ``cablewec export caspr``: CASPR's model files in and out."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from cablewec.cli.app import export_app, import_app
from cablewec.cli.common import RobotArg, robot_from

BodiesArg = Annotated[Path, typer.Argument(
    help="CASPR bodies file, e.g. CoGiRo_bodies.xml", show_default=False, metavar="BODIES_XML")]
CablesArg = Annotated[Path, typer.Argument(
    help="CASPR cables file, e.g. CoGiRo_cables.xml", show_default=False, metavar="CABLES_XML")]
ImportNameOpt = Annotated[str | None, typer.Option(
    "--name", help="The robot's name (default the link's name).", show_default=False,
    metavar="TEXT")]
ExportNameOpt = Annotated[str | None, typer.Option(
    "--name", help="The files' stem (default the robot's name made a file name).",
    show_default=False, metavar="STEM")]


@import_app.command("caspr", short_help="A robot file from CASPR's bodies and cables XML.")
def import_caspr(
    bodies: BodiesArg,
    cables: CablesArg,
    out: Annotated[Path, typer.Option(
        "--out", "-o", help="The robot file to write (.toml), atomically.", show_default=False,
        metavar="ROBOT_TOML")],
    cable_set: Annotated[str | None, typer.Option(
        "--cable-set", help="The cable set (<cable_set id=...>); default the file's "
        "default_cable_set.", show_default=False, metavar="ID")] = None,
    name: ImportNameOpt = None,
) -> None:
    """A robot file from CASPR's model files (*_bodies.xml, *_cables.xml).

    One rigid link (joint SPATIAL_EULER_XYZ, PLANAR_XY, PLANAR_XZ or PLANAR_YZ), ideal cables with
    point attachments; q_initial becomes the named pose home (--pose home). Multi-link bodies,
    other joints, springs and pulleys are refused. See docs/caspr.md.

    Examples:

    \b
      cablewec import caspr CoGiRo_bodies.xml CoGiRo_cables.xml \\
          --out cogiro.toml
      cablewec import caspr CAROCA_bodies.xml CAROCA_cables.xml \\
          --cable-set original --out caroca.toml
      cablewec wec cogiro.toml --pose home --direction +z
    """
    from cablewec.io.caspr import read_caspr
    from cablewec.io.output import check_outputs
    from cablewec.io.robot_toml import write_robot

    (target,) = check_outputs([out], inputs=[bodies, cables], suffixes=(".toml",),
                              what="robot file")
    model = read_caspr(bodies, cables, cable_set=cable_set, name=name)
    write_robot(model.robot, target, header=model.header())
    r = model.robot
    kind = f"planar, plane {r.plane}" if r.planar else "spatial"
    print(f"{target}: {r.name} [{kind}], {r.m} cables, cable set {model.cable_set!r}, "
          f"joint {model.joint_type}")


@export_app.command("caspr", short_help="CASPR's bodies and cables XML from a robot file.")
def export_caspr(
    robot_file: RobotArg,
    out: Annotated[Path, typer.Option(
        "--out", "-o", help="The directory to write into (created if missing).",
        show_default=False, metavar="DIR")],
    name: ExportNameOpt = None,
    pose: Annotated[str, typer.Option(
        "--pose", help="The named pose written as CASPR's q_initial.",
        metavar="NAME")] = "home",
) -> None:
    """CASPR model files from a robot file: DIR/NAME_bodies.xml, NAME_cables.xml and an empty
    NAME_trajectories.xml (CASPR's loader requires it); prints the line to add to CASPR's
    data/model_config/models/models_list.csv. See docs/caspr.md.

    Examples:

    \b
      cablewec export caspr examples/cogiro.toml --out cogiro_caspr
      cablewec export caspr examples/kntu_planar.toml --out kntu --name KNTU_copy
    """
    from cablewec.io.caspr import write_caspr

    robot = robot_from(robot_file)
    res = write_caspr(robot, out, name=name, pose=pose)
    for p in res.paths:
        print(p)
    print("add to CASPR's data/model_config/models/models_list.csv (with the folder copied to "
          "the path it names):")
    print(res.models_list_entry)

"""The module documents itself: docstrings for help(), and a type stub beside it naming what it has."""
import ast
import os
import pydoc

import ompl_mav

PUBLIC = ["World", "PlanResult", "Candidate", "SmoothResult", "Trajectory",
          "plan", "planners", "smooth", "fly", "benchmark"]


def test_help_is_readable():
    text = pydoc.render_doc(ompl_mav, renderer=pydoc.plaintext)
    for name in PUBLIC:
        assert getattr(ompl_mav, name).__doc__, name
    assert "plan(world, start=None, goal=None, *, planner=\"MultiRRTstar\"" in text
    assert "Ctrl-C" in ompl_mav.__doc__ and "ValueError" in ompl_mav.__doc__


def test_stub_beside_the_module_names_the_public_api():
    stub = os.path.join(os.path.dirname(ompl_mav.__file__), "ompl_mav.pyi")
    tree = ast.parse(open(stub).read())
    names = {n.name for n in tree.body if isinstance(n, (ast.ClassDef, ast.FunctionDef))}
    assert set(PUBLIC) <= names
    assert {n for n in dir(ompl_mav) if not n.startswith("_")} <= names | {"Point", "Path", "Array"}


def test_planner_names_and_world_properties(forest):
    assert {"multirrtstar", "adaptiverrtstar", "rrtstar"} <= set(ompl_mav.planners())
    lower, upper = forest.bounds
    assert lower.shape == upper.shape == (3,) and forest.resolution == 0.2
    voxels = forest.occupied_voxels()
    assert voxels.ndim == 2 and voxels.shape[1] == 3 and len(voxels) > 1000
    assert (voxels >= lower - 1.0).all() and (voxels <= upper + 1.0).all()  # pillars overlap the border
    assert forest.cylinders.shape[1] == 5 and forest.boxes.shape == (0, 2, 3)
    forest_copy = ompl_mav.World.generate("forest", seed=1, resolution=0.2)
    forest_copy.goal = [-9.0, 0.5, 1.0]
    assert forest_copy.goal.tolist() == [-9.0, 0.5, 1.0]

"""Scenario files: one TOML file that describes a whole case, and reproduces its result.

The keys are the dataclasses' fields, in SI units; every key and section may be left out, and
then takes the value of the preset the file names (``paper`` when it names none), a tracking
key the default scaled to the file's payload (:func:`~samen_viz.study.case.scaled_to_mass`)::

    preset = "paper"          # the base of every key left out
    [robot]                   # RobotParams
    anchors = [[0.0, 0.0, 0.0], [10.0, 0.0, 0.0], [10.0, 12.0, 0.0], [0.0, 12.0, 0.0]]
    mass = 2.0                # kg
    [move]                    # Scenario: start, goal, eps, nodes
    goal = [5.2, 5.8, -0.55]  # m
    # or a shot through several points, in place of start and goal:
    # points = [[5.0, 6.0, -0.05], [5.1, 5.9, -0.3], [5.2, 5.8, -0.55]]
    # passes = [false, true, false]   # passed through, or a stop (the ends always stop)
    [tracking]                # the Params of PID, SlidingMode, PlantParams and SimSettings
    kp = 9600.0               # N/m

The presets hold no tracking settings: a tracking key left out takes its dataclass's default.
The same content as a dict (:func:`case_to_dict`) is the ``scenario`` block of every JSON the
package writes (``samen-viz plan --json``, ``track --json``, the app's Results), so that JSON
reads back as a scenario too (:func:`load_case` reads a ``.json`` file by its ``scenario``
key). :func:`case_to_toml` writes every key, numbers as ``repr(float)``: a file reads back to
an equal :class:`~samen_viz.study.case.Case`, bit for bit.

What a file cannot say: the controllers' names (always ``pid`` and ``smc``), and a base that
is not one of :data:`~samen_viz.config.PRESETS`; the command line's ``--ideal`` is a flag, not a
key (write the plant's values out instead).

Every mistake raises :class:`~samen_viz.errors.ScenarioFileError` naming the file, the key
(``robot.mass``) and the limit, in the dataclasses' own words.

The modules: :mod:`~samen_viz.scenario_file.keys` (the sections and every key, its kind and
unit), :mod:`~samen_viz.scenario_file.read` (:func:`load_case`, :func:`case_from_dict`) and
:mod:`~samen_viz.scenario_file.write` (:func:`case_to_dict`, :func:`scenario_to_dict`,
:func:`case_to_toml`); their names are re-exported here.
"""

from samen_viz.scenario_file.keys import KEYS, SECTIONS, SHOT_KEYS, TRACKING_PARTS, Key
from samen_viz.scenario_file.read import case_from_dict, load_case
from samen_viz.scenario_file.write import case_to_dict, case_to_toml, scenario_to_dict

__all__ = [
    "KEYS",
    "SECTIONS",
    "SHOT_KEYS",
    "TRACKING_PARTS",
    "Key",
    "case_from_dict",
    "case_to_dict",
    "case_to_toml",
    "load_case",
    "scenario_to_dict",
]

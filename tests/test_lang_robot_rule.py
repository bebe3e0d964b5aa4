"""``Program.robot_rule``: which rule makes a program robot firmware, and ``motesim flood`` refusing such a program."""

from __future__ import annotations

from motesim.cli.main import main
from motesim.lang import load_program, paper_rules


def test_robot_rule_names_the_first_rule_moving_the_robot_and_none_for_sensors():
    """The robot's Table III program is robot firmware from its first rule on; the sensors' Tables I + II are not."""
    assert load_program(paper_rules("robot", "escape")).robot_rule() == "StartMission"
    assert load_program(paper_rules("wavefront", "pull")).robot_rule() is None


def test_robot_rule_finds_a_motor_action_nested_in_an_if(tmp_path):
    """A motor action inside an ``if`` branch counts: the walk includes nested actions."""
    path = tmp_path / "nested.rules"
    path.write_text("integer n := 0.\n"
                    "defrule Maybe : boot => n := 1; if n > 0 then stop the motor engine.\n")
    assert load_program([path]).robot_rule() == "Maybe"


def test_flood_refuses_robot_firmware_with_exit_2(capsys):
    """``motesim flood --rules`` with the robot's program exits 2 naming the rule that moves the robot."""
    assert main(["flood", "--rules", *map(str, paper_rules("robot", "escape"))]) == 2
    assert "rule StartMission moves or senses like the robot" in capsys.readouterr().err

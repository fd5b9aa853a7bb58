"""ROS 2 launch file for folla, for machines with ROS 2 installed (Jazzy or Humble).

    ros2 launch launch_scripts/folla.launch.py                       # navigation nodes only
    ros2 launch launch_scripts/folla.launch.py use_sim_time:=true \
        scenario:=scenarios/thesis_sim1.yaml                          # with the simulator
    ros2 launch launch_scripts/folla.launch.py record:=run.mcap       # and record everything

Starts folla_perception (/perception), folla_planner (/global_planner),
folla_controller (/mpc_controller, publishing /cmd_vel_nav) and folla_safety
(/collision_monitor, turning /cmd_vel_nav into /cmd_vel) from target/release (build them first:
``cargo build --release``), each with its file from params/ and ``use_sim_time``; with
``scenario:=FILE`` also the simulated driver folla_sim (/wheelchair_sim), and with
``record:=FILE.mcap`` the recorder folla_record (/recorder). The same as
launch_scripts/navigation and launch_scripts/sim, for users who prefer ros2 launch.
"""
import os

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.conditions import IfCondition
from launch.substitutions import LaunchConfiguration, PythonExpression
from launch_ros.actions import Node

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))


def params_file(*names):
    """The first of params/<name> that exists, as a list for Node(parameters=...)."""
    for n in names:
        p = os.path.join(ROOT, "params", n)
        if os.path.isfile(p):
            return [p]
    return []


def generate_launch_description():
    use_sim_time = LaunchConfiguration("use_sim_time")
    bin_dir = LaunchConfiguration("bin_dir")
    scenario = LaunchConfiguration("scenario")
    record = LaunchConfiguration("record")
    sim_time = {"use_sim_time": use_sim_time}

    def exe(name):
        return [bin_dir, "/" + name]

    nodes = [
        Node(
            executable=exe("folla_perception"),
            name="perception",
            output="screen",
            parameters=params_file("perception.yaml") + [sim_time],
        ),
        Node(
            executable=exe("folla_planner"),
            name="global_planner",
            output="screen",
            parameters=params_file("planner.yaml", "global_planner.yaml") + [sim_time],
        ),
        Node(
            executable=exe("folla_controller"),
            name="mpc_controller",
            output="screen",
            parameters=params_file("controller.yaml", "mpc_controller.yaml") + [sim_time],
        ),
        Node(
            executable=exe("folla_safety"),
            name="collision_monitor",
            output="screen",
            parameters=params_file("collision_monitor.yaml") + [sim_time],
        ),
        Node(
            executable=exe("folla_sim"),
            name="wheelchair_sim",
            output="screen",
            arguments=[scenario],
            parameters=params_file("sim.yaml", "wheelchair_sim.yaml"),
            condition=IfCondition(PythonExpression(["'", scenario, "' != ''"])),
        ),
        Node(
            executable=exe("folla_record"),
            name="recorder",
            output="screen",
            arguments=["--out", record],
            parameters=[sim_time],
            condition=IfCondition(PythonExpression(["'", record, "' != ''"])),
        ),
    ]
    return LaunchDescription(
        [
            DeclareLaunchArgument(
                "use_sim_time", default_value="false",
                description="follow /clock (true with the simulator)"),
            DeclareLaunchArgument(
                "bin_dir", default_value=os.path.join(ROOT, "target", "release"),
                description="where the folla binaries are"),
            DeclareLaunchArgument(
                "scenario", default_value="",
                description="a scenario file: also start the simulated driver"),
            DeclareLaunchArgument(
                "record", default_value="",
                description="an .mcap file: also record every topic"),
        ]
        + nodes
    )

<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>sensor_placement_ros</name>
  <version>0.1.0</version>
  <description>
    Plans camera networks for triangulation-based robot localization (after Tekdas and Isler,
    "Sensor Placement for Triangulation Based Localization") and serves placement,
    localization and pair assignment as ROS 2 services.
  </description>

  <maintainer email="maintainers@sensor-placement.example.org">sensor_placement_ros maintainers</maintainer>

  <license>Apache License 2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>action_msgs</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>ros2launch</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>tf2_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>sensor_placement_interfaces</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-shapely</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <!-- PuLP is the Debian/Ubuntu package python3-pulp (which pulls in coinor-cbc). The
       standard rosdep database has no key of that name: rosdep install needs
       skip-keys python3-pulp and PuLP installed apart (README, "Building in a ROS 2
       workspace"). The optional solver back-ends highspy and ortools have no rosdep key;
       install them with pip (see requirements.txt). -->
  <exec_depend>python3-pulp</exec_depend>

  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>
  <test_depend>python3-pytest-timeout</test_depend>
  <test_depend>std_srvs</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>

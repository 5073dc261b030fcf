<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>vehicle_sim</name>
  <version>0.4.0</version>
  <description>Live ROS 2 vehicle-dynamics simulation: nonlinear single-track chassis, brush /
    Magic Formula / linear tyres, scenario player, MCAP recorder and analysis tools.</description>
  <maintainer email="maintainers@vehicle-sim.example.com">vehicle_sim maintainers</maintainer>
  <license>Apache-2.0</license>

  <!-- test/test_package_xml.py checks these against what the code imports. -->
  <exec_depend>rclpy</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <!-- launch/vehicle_sim.launch.py -->
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-numba</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <!-- no rosdep key: exec_depend pip mcap -->
  <!-- no rosdep key: exec_depend pip textual -->
  <!-- no rosdep key: exec_depend pip foxglove-sdk -->
  <!-- vehicle-sim sweep: the cases on Dask distributed, results as Parquet -->
  <!-- no rosdep key: exec_depend pip dask[distributed] -->
  <!-- no rosdep key: exec_depend pip pyarrow -->
  <!-- no rosdep key: exec_depend pip threadpoolctl -->

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>
  <test_depend>python3-rosbags-pip</test_depend>
  <test_depend>python3-websockets</test_depend>
  <!-- no rosdep key: test_depend pip playwright -->
  <!-- pytest plugins, named in pytest.ini and .ci/run, imported by no file -->
  <test_depend>python3-pytest-timeout</test_depend>
  <test_depend>python3-pytest-xdist</test_depend>

  <!-- the Sphinx site in docs/ (rosdoc2.yaml) -->
  <doc_depend>python3-sphinx</doc_depend>
  <doc_depend>python3-myst-parser-pip</doc_depend>
  <!-- no rosdep key: doc_depend pip sphinx-mathjax-offline -->

  <export>
    <build_type>ament_python</build_type>
    <rosdoc2>rosdoc2.yaml</rosdoc2>
  </export>
</package>

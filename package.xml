<?xml version="1.0"?>
<package format="2">
  <name>soil_dem</name>
  <version>0.1.0</version>
  <description>
    Discrete element method (DEM) engine for soil-tool interaction: a ROS-free engine library
    (soil_dem_engine), the headless command-line tool soil_dem, the ROS node soil_dem_node
    (joint trajectories in; bucket wrench, fill, energy, particles and /clock out; HDF5 logs),
    and their tests.
  </description>
  <maintainer email="dev@soil-dem.invalid">soil_dem developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>

  <build_depend>eigen</build_depend>
  <build_export_depend>eigen</build_export_depend>
  <depend>yaml-cpp</depend>
  <depend>hdf5</depend>
  <depend>liburdfdom-dev</depend>
  <depend>liborocos-kdl-dev</depend>
  <depend>assimp</depend>
  <depend>libnlopt-dev</depend>
  <exec_depend>python3-distributed</exec_depend>

  <!-- The ROS node (src/ros): keep in step with SOIL_DEM_ROS_COMPONENTS in CMakeLists.txt. -->
  <build_depend>message_generation</build_depend>
  <exec_depend>message_runtime</exec_depend>
  <build_export_depend>message_runtime</build_export_depend>
  <depend>roscpp</depend>
  <depend>roslib</depend>
  <depend>rosgraph_msgs</depend>
  <depend>std_msgs</depend>
  <depend>std_srvs</depend>
  <depend>geometry_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>trajectory_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>tf2_ros</depend>
  <depend>urdf</depend>
  <exec_depend>robot_state_publisher</exec_depend>
  <exec_depend>rosbag</exec_depend>
  <exec_depend>roslaunch</exec_depend>

  <test_depend>rosunit</test_depend>
  <test_depend>gtest</test_depend>
  <test_depend>rostest</test_depend>
</package>

<?xml version="1.0"?>
<package format="2">
  <name>soil_dem</name>
  <version>0.1.0</version>
  <description>
    Discrete element method (DEM) engine for soil-tool interaction: a ROS-free engine library
    (soil_dem_engine), the headless command-line tool soil_dem, and their tests.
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

  <!-- The ROS node's dependencies (roscpp, tf2_ros, *_msgs, urdf, ...) join with src/ros. -->

  <test_depend>rosunit</test_depend>
  <test_depend>gtest</test_depend>
</package>

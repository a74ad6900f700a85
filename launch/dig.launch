<?xml version="1.0"?>
<!-- The dig: robot description, robot_state_publisher (tf of every link from joint_states),
     soil_dem_node with config/node.yaml, and optionally the demo trajectory publisher, rviz and
     rosbag recording. The simulator owns time (/clock), so every node uses simulated time.
     Names are relative, so the file can be included in a namespace (<include ns="sim_a" ...>);
     a second simulator on the same master needs publish_clock:=false (docs/ros-node.md).

       roslaunch soil_dem dig.launch demo:=true record:=true bag:=/tmp/dig.bag
     Arguments: see below; docs/ros-node.md. -->
<launch>
  <arg name="scene" default="$(find soil_dem)/config/scenes/small_dig.yaml" doc="scene YAML (soil, bed, outputs)"/>
  <arg name="urdf" default="$(find soil_dem)/urdf/excavator_plain.urdf" doc="robot URDF (robot_description)"/>
  <arg name="params" default="$(find soil_dem)/config/node.yaml" doc="soil_dem_node parameters"/>
  <arg name="demo" default="false" doc="send one dig cycle from demo_trajectory_node"/>
  <arg name="rviz" default="false" doc="start rviz with config/soil_dem.rviz"/>
  <arg name="record" default="false" doc="record wrench, fill, energy, status, joint states, commands and tf to a bag"/>
  <arg name="bag" default="$(env HOME)/.ros/soil_dem_dig.bag" doc="bag file for record:=true"/>
  <arg name="log_file" default="" doc="HDF5 log (empty: none)"/>
  <arg name="real_time_factor" default="1.0" doc="1 = real time, 0 = as fast as possible"/>
  <arg name="max_sim_time" default="0" doc="s; stop there and shut the launch down (0: never)"/>
  <arg name="threads" default="0" doc="engine threads (0: scene / OpenMP default)"/>
  <arg name="preset" default="" doc="accurate, balanced, interactive or none (empty: the scene's simulation.preset)"/>
  <arg name="scene_overrides" default="[]" doc="YAML list of &quot;key.path=value&quot; applied to the scene"/>
  <arg name="start_paused" default="false" doc="wait for ~resume or ~step"/>
  <arg name="publish_clock" default="true" doc="false for a second simulator on the same master"/>
  <arg name="launch_prefix" default="" doc="run soil_dem_node under a tool, e.g. &quot;heaptrack&quot; or &quot;gdb -ex run --args&quot;"/>

  <!-- Global, also when this file is included in a namespace (<include ns="...">): every node
       of the master runs on the simulator's clock. -->
  <param name="/use_sim_time" value="true"/>
  <param name="robot_description" textfile="$(arg urdf)"/>

  <!-- ignore_timestamp: while the simulator waits paused at t = 0 every joint state is stamped 0,
       and robot_state_publisher would publish none of them (it waits for a stamp one publish
       interval after the last, 0): no robot in rviz before the run. -->
  <node pkg="robot_state_publisher" type="robot_state_publisher" name="robot_state_publisher">
    <param name="publish_frequency" value="50.0"/>
    <param name="ignore_timestamp" value="true"/>
  </node>

  <node pkg="soil_dem" type="soil_dem_node" name="soil_dem" output="screen" required="true"
        launch-prefix="$(arg launch_prefix)">
    <rosparam command="load" file="$(arg params)"/>
    <param name="scene" value="$(arg scene)"/>
    <param name="log_file" value="$(arg log_file)"/>
    <param name="real_time_factor" value="$(arg real_time_factor)"/>
    <param name="max_sim_time" value="$(arg max_sim_time)"/>
    <param name="threads" value="$(arg threads)"/>
    <param name="preset" type="str" value="$(arg preset)"/>
    <param name="start_paused" value="$(arg start_paused)"/>
    <param name="publish_clock" value="$(arg publish_clock)"/>
    <rosparam param="scene_overrides" subst_value="true">$(arg scene_overrides)</rosparam>
  </node>

  <node if="$(arg demo)" pkg="soil_dem" type="demo_trajectory_node" name="demo_trajectory" output="screen">
    <param name="scene" value="$(arg scene)"/>
  </node>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find soil_dem)/config/soil_dem.rviz"/>

  <!-- The command topic too, so that a run can be replayed from its bag (names relative to the
       launch's namespace, as the node advertises them; /clock, /tf and /diagnostics are global). -->
  <node if="$(arg record)" pkg="rosbag" type="record" name="record"
        args="-O $(arg bag) soil_dem/bucket_wrench soil_dem/bucket_wrench_world soil_dem/bucket_fill
              soil_dem/dig_energy soil_dem/status joint_states bucket_controller/command /tf /tf_static /clock
              /diagnostics"/>
</launch>

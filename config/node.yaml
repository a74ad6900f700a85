# soil_dem_node parameters (docs/ros-node.md). Rates are per second of simulated time except
# viz_rate and diagnostics_period (wall-clock).
command_topic: bucket_controller/command
max_start_delay: 60.0       # s, reject trajectories stamped further ahead (wall-clock stamps); 0: no bound
enforce_velocity_limits: true  # saturate the followed motion to the URDF joint velocity limits
                            # (false for studies: the time step then does not cover faster motion)
wrench_rate: 100.0          # Hz, ~bucket_wrench (averaged over each interval)
publish_world_wrench: true  # also ~bucket_wrench_world (world frame)
fill_rate: 10.0             # Hz, ~bucket_fill
energy_rate: 10.0           # Hz, ~dig_energy
joint_state_rate: 50.0      # Hz, joint_states
clock_rate: 200.0           # Hz, /clock
publish_clock: true         # false for a second simulator on the same master
viz_rate: 10.0              # Hz wall-clock, ~particles (only built while someone subscribes)
viz_mode: both              # cloud (PointCloud2) | markers (SPHERE_LIST) | both
viz_max_speed: 1.0          # m/s, red end of the marker colour scale
log_interval: 0.1           # s, particle frames in the HDF5 log
log_series_rate: 100.0      # Hz, joint/bucket/fill/energy rows in the HDF5 log
log_compression: 4          # gzip level 0-9
diagnostics_period: 2.0     # s wall-clock, /rosout and /diagnostics
start_paused: false

# Reference dig: the setting of "Excavator buckets" n.d. (Numerical analysis of the performance
# of excavator buckets for dry granular media, docs/references.md; Tables 1 and 2, case 2: Soil 1,
# bucket without teeth, no cohesion).
#
# Soil 1 (Table 1): diameters 30-60 mm, linear contact Kn 3.5e5 N/m, Kt 1e5 N/m, mu 0.34,
# porosity 0.47, rolling resistance on. The paper gives the grading only as Dmin, Dmax, Cu = 1.56
# and Cc = 1.11; the sieve curve below has exactly those: D10 = 33 mm, D30 = 43.4 mm
# (D30^2 / (D10 D60) = 1.11), D60 = 51.5 mm (D60 / D10 = 1.56). The paper gives no density,
# restitution or rolling coefficient: 2650 kg/m3, restitution 0.3 and rolling_friction 0.1 are
# this scene's choices (its damping "G = -0.2 1/s" has no counterpart here).
#
# Bed: 5.2 m along the dig (x 3.2 .. 8.4) x 2.0 m across x 0.9 m deep (ground at z = 0), in a
# bin; the particle count is what porosity 0.47 gives for that bed (0.53 x 9.36 m3 of solid, 0.2578 of the 1.85 m tall insertion region),
# inserted at random into the taller bin and deposited under gravity (deposition: the bucket waits
# at its start pose). Deposition
# packs these frictional spheres denser than 0.47, so the settled surface lies below z = 0.
#
# Dig: the bucket tip follows the circle of "Excavator buckets" n.d., radius 3.20 m at 0.41 m/s,
# centre (6.0, 2.7) in the arm's x-z plane, so its lowest point is 0.50 m below the ground; it
# starts in the air at (8.64, 0.89) (polar angle -0.60 rad), enters the bed near x = 7.7, crosses it
# towards the machine, leaves the ground near x = 4.3 and is lifted out to 0.54 m above the ground
# at x = 3.64 (polar angle -2.40 rad), clear of the bin's end wall at x = 3.2: 5.76 m of arc in
# 14.0 s. The tip pitch follows the arc (tangent - 0.10 rad; a larger offset is out of the
# arm's reach at the start point). At the start pose the bucket's lowest point over the bin is at
# z = 1.01 m, above the insertion region (top 0.95 m), so no grain lands on it. Plain bucket of urdf/; for the toothed bucket set
# tools.0.robot.urdf=../../urdf/excavator_teeth.urdf; Soil 2 is in bench/bucket_study.
#
# Size and cost (docs/bucket-study.md): `soil_dem check config/scenes/reference_dig.yaml`.
name: reference_dig
materials:
  - {name: gravel, density: 2650, youngs_modulus: 5.0e7, poisson_ratio: 0.25}
  - {name: steel, density: 7800, youngs_modulus: 2.0e11, poisson_ratio: 0.3}
interactions:
  - {materials: [gravel, gravel], normal: linear, normal_stiffness: 3.5e5, tangential_stiffness: 1.0e5,
     restitution: 0.3, friction: 0.34, rolling_friction: 0.1}
  - {materials: [gravel, steel], normal: linear, normal_stiffness: 3.5e5, tangential_stiffness: 1.0e5,
     restitution: 0.3, friction: 0.34, rolling_friction: 0.1}
domain: {min: [2.5, -1.5, -1.2], max: [10.0, 1.5, 4.5]}
particles:
  - random:
      material: gravel
      region: {box: {min: [3.2, -1.0, -0.9], max: [8.4, 1.0, 0.95]}}
      grading: {sieve: [[0.030, 0], [0.033, 10], [0.0434, 30], [0.0515, 60], [0.060, 100]]}
      solid_fraction: 0.2578
walls:
  - name: bin
    material: steel
    box: {min: [3.2, -1.0, -0.9], max: [8.4, 1.0, 1.2], faces: [xmin, xmax, ymin, ymax, zmin]}
tools:
  - name: bucket
    material: steel
    sphero_radius: 0.01
    robot:
      urdf: ../../urdf/excavator_plain.urdf
      bucket_link: bucket
      arc: {centre: [6.0, 2.7], radius: 3.20, start_angle: -0.60, sweep: -1.80, tip_speed: 0.41,
            pitch: follow_arc, pitch_offset: -0.10, sample_interval: 0.05}
simulation:
  gravity: [0, 0, -9.81]
  # 0.25 of the critical step, full stiffness, the grains as given (docs/speed-accuracy.md)
  preset: accurate
  duration: 14.5
  seed: 2
  global_damping: 0.0
deposition: {kinetic_energy_per_particle: 1.0e-4, max_time: 3.0, check_interval: 0.05}
outputs:
  timeseries:
    file: timeseries.csv
    interval: 0.02
    quantities: [time, kinetic_energy, particle_count, tool_forces, tool_torques, tool_forces_body,
                 tool_torques_body, tool_wrench_mean, tool_pose, tool_work, tool_fill, tool_energy_per_volume]
  frames: {file: frames.h5, interval: 0.5, compression: 4}

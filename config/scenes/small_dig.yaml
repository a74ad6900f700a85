# Small dig (docs/scene-format.md, "tools"): the plain bucket of urdf/excavator_plain.urdf digs
# a coarse gravel bed along a joint trajectory: it comes down from the air, enters the bed at
# about t = 0.8 s, drags towards the machine, curls and lifts out by t = 5.5 s.
#
# Soil: the Soil 1 contact parameters of "Excavator buckets" n.d. (linear law, Kn 3.5e5 N/m,
# Kt 1e5 N/m, mu 0.34; docs/references.md), but coarser than its 30-60 mm (here 40-70 mm, uniform in
# diameter) so that the run stays under a minute on two cores; restitution 0.3 and the steel-gravel
# pair (same law and stiffness, mu 0.34) are this scene's choices, and rolling resistance is left
# off. The bed (1.5 m x 1.24 m, ~0.40 m deep, 4550 spheres, surface near z = 0) is made by random
# insertion into the bin and gravity deposition (the bucket waits in the air meanwhile). The lip
# cuts about 0.1 m deep and stays at least 0.29 m (four grain diameters) above the bin floor: in a
# 0.22 m bed the curl pressed grains onto the floor (49 kN normal force on the bucket at t = 3.9 s,
# against 15 kN here; draft peak 12.6 kN against 5.7 kN; measured with `soil_dem run`, 2 threads,
# 2026-12-15, before the tool-contact fix of 2026-12-17; after it, at one thread: vertical peak 12.1 kN,
# draft peak per step 3.2 kN, docs/tool-contact.md). The world frame is the excavator's base frame: ground at z = 0, the machine at x = 0,
# the arm digging in the x-z plane.
#
#   soil_dem run config/scenes/small_dig.yaml          (make demo-cli: --out out/demo-cli)
#   /usr/bin/python3 scripts/plot_run.py out/demo-cli  (PNG plots of the timeseries)
name: small_dig
materials:
  - {name: gravel, density: 2650, youngs_modulus: 5.0e7, poisson_ratio: 0.25}
  - {name: steel, density: 7800, youngs_modulus: 2.0e11, poisson_ratio: 0.3}
interactions:
  - {materials: [gravel, gravel], normal: linear, normal_stiffness: 3.5e5, tangential_stiffness: 1.0e5,
     restitution: 0.3, friction: 0.34}
  - {materials: [gravel, steel], normal: linear, normal_stiffness: 3.5e5, tangential_stiffness: 1.0e5,
     restitution: 0.3, friction: 0.34}
domain: {min: [3.5, -1.5, -0.5], max: [7.5, 1.5, 2.5]}
particles:
  - random:
      material: gravel
      region: {box: {min: [4.7, -0.62, -0.40], max: [6.2, 0.62, 0.25]}}
      grading: {uniform: {min_diameter: 0.040, max_diameter: 0.070}}
      count: 4550
walls:
  - name: bin
    material: steel
    box: {min: [4.7, -0.62, -0.40], max: [6.2, 0.62, 0.5], faces: [xmin, xmax, ymin, ymax, zmin]}
tools:
  - name: bucket
    material: steel
    sphero_radius: 0.01
    robot:
      urdf: ../../urdf/excavator_plain.urdf
      bucket_link: bucket
      trajectory:
        # Tip (x, z) and pitch per waypoint: (6.0, 0.5, -95 deg), (5.85, -0.09, -108), (5.35, -0.11,
        # -120), (5.1, -0.05, -135), (5.0, 0.25, -160), (5.0, 0.9, -168); cubic segments.
        joints: [boom_joint, stick_joint, bucket_joint]
        points:
          - {time_from_start: 0.0, positions: [0.5069, 0.1734, 0.0616], velocities: [0.0000, 0.0000, 0.0000]}
          - {time_from_start: 1.2, positions: [0.3865, 0.2525, -0.1239], velocities: [-0.0522, 0.0025, -0.1181]}
          - {time_from_start: 2.6, positions: [0.3713, 0.1799, -0.2455], velocities: [-0.0220, -0.0187, -0.1735]}
          - {time_from_start: 3.4, positions: [0.3381, 0.2113, -0.5056], velocities: [-0.0538, 0.0874, -0.4700]}
          - {time_from_start: 4.2, positions: [0.2852, 0.3198, -0.9975], velocities: [0.0119, 0.0652, -0.4371]}
          - {time_from_start: 5.0, positions: [0.3571, 0.3157, -1.2049], velocities: [0.0000, 0.0000, 0.0000]}
simulation:
  gravity: [0, 0, -9.81]
  # 0.25 of the critical step, full stiffness, the grains as given (docs/speed-accuracy.md)
  preset: accurate
  duration: 5.5
  seed: 2
  global_damping: 0.0
deposition: {kinetic_energy_per_particle: 1.0e-4, max_time: 1.5, check_interval: 0.05}
outputs:
  timeseries:
    file: timeseries.csv
    interval: 0.02
    quantities: [time, kinetic_energy, particle_count, tool_forces, tool_torques, tool_forces_body,
                 tool_work, tool_fill]
  # Coarse particle snapshots (23 frames, a few MB) (scripts/read_frames.py).
  frames: {file: frames.h5, interval: 0.25, compression: 4}

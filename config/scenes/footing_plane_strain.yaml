# A shallow strip footing on a plane-strain bed (docs/lab-tests.md, "Shallow strip footing";
# seed 001, the reduced model of a footing on rods loaded to failure):
#   soil_dem labtest footing config/scenes/footing_plane_strain.yaml --threads 1
#   /usr/bin/python3 scripts/plot_footing.py out/footing_plane_strain
# 2150 discs of 4-6 mm (spheres on y = 0) rained into a bin 0.30 m wide with the friction lowered
# to 0.1 (a dense bed, about 0.17 m deep), then the scene's friction 0.5 and rolling friction 0.1.
# A rough steel footing of B = 0.1 m (B / d = 20, 0.1 m from each wall, the bed 1.7 B deep) is
# lowered onto the bed and pushed down at 20 mm/s to s / B = 0.2; q_u is compared
# with Terzaghi's 0.5 gamma B N_gamma at 35 degrees (Meyerhof's N_gamma).
name: footing_plane_strain

materials:
  - {name: grain, density: 2600, youngs_modulus: 5.0e7, poisson_ratio: 0.25}
  - {name: steel, density: 7800, youngs_modulus: 2.0e11, poisson_ratio: 0.3}

interactions:
  - {materials: [grain, grain], normal: linear, normal_stiffness: 2.0e4, restitution: 0.3, friction: 0.5, rolling_friction: 0.1}
  # The footing's base and the bin are rough (Terzaghi's footing is).
  - {materials: [grain, steel], normal: linear, normal_stiffness: 2.0e4, restitution: 0.3, friction: 0.5}

domain: {min: [-0.01, -0.05, -0.01], max: [0.31, 0.05, 0.7]}

particles:
  - random:
      material: grain
      region: {box: {min: [0, -0.01, 0], max: [0.30, 0.01, 0.6]}}
      grading: {uniform: {min_diameter: 0.004, max_diameter: 0.006}}
      count: 2150

walls:
  # Open at the top; plane strain needs no y faces (the discs never leave y = 0).
  - {name: bin, material: steel, box: {min: [0, -1, 0], max: [0.30, 1, 2], faces: [xmin, xmax, zmin]}}

simulation:
  duration: 1.0      # not used by `soil_dem labtest` (the settlement sets the loading time)
  plane_strain: true
  seed: 3
  global_damping: 0.1
  threads: 0

deposition: {kinetic_energy_per_particle: 1.0e-7, max_time: 3, check_interval: 0.02, friction: 0.1}

labtest:
  kind: footing
  bin: bin
  material: steel
  width: 0.1
  speed: 0.02
  max_settlement: 0.2
  record_interval: 0.005
  ultimate_settlement: 0.1
  peak_drop: 0.05
  friction_angle: 35
  n_gamma: meyerhof
  inertial_number_limit: 2.0e-3

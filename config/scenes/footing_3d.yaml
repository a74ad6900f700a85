# A shallow strip footing on a 3-D bed of spheres (docs/lab-tests.md, "Shallow strip footing"):
#   soil_dem labtest footing config/scenes/footing_3d.yaml --threads 1
#   /usr/bin/python3 scripts/plot_footing.py out/footing_3d
# 1600 spheres of 8-12 mm rained into a bin 0.24 m long (x), 0.05 m wide (y, five diameters) with
# the friction lowered to 0.1 (about 0.12 m deep), then the scene's friction 0.5 and rolling
# friction 0.1. The rough footing, B = 0.06 m (B / d = 6), spans the bin's y extent: a strip held
# in plane strain by the smooth y faces, q = F / (B L) with L = 0.05 m.
name: footing_3d

materials:
  - {name: grain, density: 2600, youngs_modulus: 5.0e7, poisson_ratio: 0.25}
  - {name: steel, density: 7800, youngs_modulus: 2.0e11, poisson_ratio: 0.3}
  - {name: glass, density: 2500, youngs_modulus: 5.0e7, poisson_ratio: 0.25}

interactions:
  - {materials: [grain, grain], normal: linear, normal_stiffness: 4.0e4, restitution: 0.3, friction: 0.5, rolling_friction: 0.1}
  # The footing's base and the bin's x faces and floor are rough; the y faces smooth (plane strain).
  - {materials: [grain, steel], normal: linear, normal_stiffness: 4.0e4, restitution: 0.3, friction: 0.5}
  - {materials: [grain, glass], normal: linear, normal_stiffness: 4.0e4, restitution: 0.3, friction: 0.0}

domain: {min: [-0.01, -0.01, -0.01], max: [0.25, 0.06, 0.7]}

particles:
  - random:
      material: grain
      region: {box: {min: [0, 0, 0], max: [0.24, 0.05, 0.6]}}
      grading: {uniform: {min_diameter: 0.008, max_diameter: 0.012}}
      count: 1600

walls:
  - {name: bin, material: steel, box: {min: [0, 0, 0], max: [0.24, 0.05, 2], faces: [xmin, xmax, zmin]}}
  - {name: sides, material: glass, box: {min: [0, 0, 0], max: [0.24, 0.05, 2], faces: [ymin, ymax]}}

simulation:
  duration: 1.0      # not used by `soil_dem labtest` (the settlement sets the loading time)
  seed: 3
  global_damping: 0.1
  threads: 0

deposition: {kinetic_energy_per_particle: 1.0e-7, max_time: 3, check_interval: 0.02, friction: 0.1}

labtest:
  kind: footing
  bin: bin
  material: steel
  width: 0.06
  speed: 0.015
  max_settlement: 0.2
  record_interval: 0.005
  friction_angle: 35
  inertial_number_limit: 5.0e-3

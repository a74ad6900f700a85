# Direct shear of a sand-like sample in a split box (docs/lab-tests.md, seed 004):
#   soil_dem labtest direct_shear config/scenes/direct_shear_sand.yaml
# 1330 spheres of 1.6-2.4 mm generated loose in a 24 x 36 mm box (12 x 18 mean diameters),
# consolidated by the cap under each normal stress with the grains' friction lowered to 0.1 (a
# dense sample: peak, dilation, softening), then sheared by moving the lower half at 40 mm/s to
# 30 % of the box length (at 20 % the residual still moved by 6 % within its window). The
# seed's box is 100 x 100 x 37.1 mm and moves at 3 mm/min; the size-scaled linear law is scale
# invariant (seed 000), so the small grains stand for a sand of any size with the same stiffness
# number E/sigma_n (1000 to 333 here), and the speed keeps the
# inertial number below 1e-3 (0.00065 at 100 kPa, shear band 10 mean diameters).
name: direct_shear_sand

materials:
  - {name: sand, density: 2650, youngs_modulus: 1.0e8, poisson_ratio: 0.25}
  - {name: steel, density: 7800, youngs_modulus: 1.0e8, poisson_ratio: 0.3}

interactions:
  - {materials: [sand, sand], normal: scaled_linear, restitution: 0.3, friction: 0.5, rolling_friction: 0.1}
  # Smooth box and cap (no wall friction): the halves carry the shear through their sides.
  - {materials: [sand, steel], normal: scaled_linear, restitution: 0.3, friction: 0.0}

domain: {min: [-0.03, -0.03, -0.01], max: [0.03, 0.03, 0.035]}

particles:
  - random:
      material: sand
      region: {box: {min: [-0.012, -0.018, 0.0], max: [0.012, 0.018, 0.024]}}
      grading: {uniform: {min_diameter: 0.0016, max_diameter: 0.0024}}
      count: 1330

# The cap; the two halves are built by the test from labtest.box (mesh tools of the cap's material).
walls:
  - {name: cap, material: steel, plane: {point: [0, 0, 0.0245], normal: [0, 0, -1]}}

simulation:
  gravity: [0, 0, 0]
  time_step: {fraction_of_critical: 0.3}
  duration: 1.0      # not used by `soil_dem labtest` (max_displacement ends the shearing)
  seed: 1
  global_damping: 0.1
  threads: 0

labtest:
  kind: direct_shear
  top: cap
  box: {length: 0.024, width: 0.036, lower_height: 0.006, upper_height: 0.019}
  gap: 0.0
  normal_stresses: [100.0e+3, 200.0e+3, 300.0e+3]
  shear_speed: 0.04          # m/s
  max_displacement: 0.0072   # m (30 % of the box length: the residual settles, docs/lab-tests.md)
  record_interval: 4.8e-5    # m
  shear_band_thickness: 10   # mean diameters
  residual_fraction: 0.3333  # the last third (the issue's residual criterion)
  inertial_number_limit: 1.0e-3
  servo: {fraction: 0.05, max_speed: 0.5}
  consolidation: {friction: 0.1, global_damping: 0.5, tolerance: 0.05, kinetic_ratio: 1.0e-2, check_interval: 2.0e-4, max_time: 1.0}

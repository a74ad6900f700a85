# A graded sand sample prepared to porosity 0.38 by radius expansion (docs/particle-models.md),
# then settled under gravity. Save it for lab tests and digs:
#   soil_dem run config/scenes/prepared_sand.yaml --save-bed sand_bed.h5
# and start another scene from it with `particles: {from_file: sand_bed.h5}`.
name: prepared_sand
materials:
  - {name: sand, density: 2650, youngs_modulus: 5.0e7, poisson_ratio: 0.25}
  - {name: steel, density: 7800, youngs_modulus: 2.0e11, poisson_ratio: 0.3}
interactions:
  - {materials: [sand, sand], normal: hertz, restitution: 0.3, friction: 0.5}
  - {materials: [sand, steel], normal: hertz, restitution: 0.3, friction: 0.5}
domain: {min: [-0.01, -0.01, -0.01], max: [0.07, 0.07, 0.07]}
particles:
  - random:
      material: sand
      region: {box: {min: [0, 0, 0], max: [0.06, 0.06, 0.06]}}
      grading: {sieve: [[0.003, 0], [0.004, 30], [0.006, 100]]}
      solid_fraction: 0.3
walls:
  - {name: box, material: steel, box: {min: [0, 0, 0], max: [0.06, 0.06, 0.06]}}
simulation: {duration: 0.01, seed: 5}
deposition: {kinetic_energy_per_particle: 1e-10, max_time: 2, check_interval: 0.01}
preparation:
  radius_expansion:
    target_porosity: 0.38
    region: {min: [0.008, 0.008, 0.008], max: [0.052, 0.052, 0.045]}

# Equant and flat gravel grains as clumps of overlapping spheres (Orosz et al. n.d., Fig. 2;
# docs/references.md) poured into a box. docs/particle-models.md describes the clump model.
name: gravel_clumps
materials:
  - {name: gravel, density: 2650, youngs_modulus: 1.0e8, poisson_ratio: 0.25}
  - {name: steel, density: 7800, youngs_modulus: 2.0e11, poisson_ratio: 0.3}
interactions:
  - {materials: [gravel, gravel], normal: hertz, restitution: 0.5, friction: 0.5}
  - {materials: [gravel, steel], normal: hertz, restitution: 0.5, friction: 0.5}
domain: {min: [-0.01, -0.01, -0.01], max: [0.11, 0.11, 0.3]}
particles:
  - clumps: {material: gravel, template: equant, scale: 0.02, region: {min: [0, 0, 0], max: [0.1, 0.1, 0.25]}, count: 60}
  - clumps: {material: gravel, template: flat, scale: 0.02, region: {min: [0, 0, 0], max: [0.1, 0.1, 0.25]}, count: 60}
walls:
  - {name: box, material: steel, box: {min: [0, 0, 0], max: [0.1, 0.1, 0.3], faces: [xmin, xmax, ymin, ymax, zmin]}}
simulation: {duration: 0.3}
outputs:
  timeseries:
    interval: 0.01
    quantities: [time, kinetic_energy, rotational_kinetic_energy, gravitational_energy, energy_balance,
                 contact_count]

# A plane-strain sample of aluminium rods prepared by undercompaction in layers, after "Shallow
# foundation" n.d. (sample generation, docs/references.md; Table 2: damping 0, compression velocity
# 5 m/s, porosity 0.22) at a third of its 1,907 rods: radii 1.6 and 3.0 mm, 3:2 by mass (5.3 small
# rods per large one), in a box 0.11 m wide. Rod stiffness and friction from "Shallow foundation"
# n.d., Table 5 (E = 80 MPa, 11 degrees); the restitution 0.3 is ours (the paper's Yade run needs
# none to settle, this engine's damping is off). The target is 0.16, not the paper's 0.22: under
# gravity these rods (mu = 0.194) deposit at an area porosity of about 0.16, so a looser target is
# not held by the piston (the layers sink below their strokes: asked for 0.22 this scene ends at
# 0.160; docs/particle-models.md).
#   soil_dem run config/scenes/undercompaction_2d.yaml --save-bed rods_bed.h5
name: undercompaction_2d
materials:
  - {name: aluminium, density: 2700, youngs_modulus: 8.0e7, poisson_ratio: 0.2}
  - {name: steel, density: 7800, youngs_modulus: 2.0e11, poisson_ratio: 0.3}
interactions:
  - {materials: [aluminium, aluminium], normal: hertz, restitution: 0.3, friction: 0.194}
  - {materials: [aluminium, steel], normal: hertz, restitution: 0.3, friction: 0.194}
domain: {min: [-0.01, -0.05, -0.01], max: [0.12, 0.05, 0.35]}
particles:
  - random:
      material: aluminium
      region: {box: {min: [0, -0.01, 0], max: [0.11, 0.01, 0.3]}}
      grading: {uniform: {min_diameter: 0.006, max_diameter: 0.006}}
      count: 95
  - random:
      material: aluminium
      region: {box: {min: [0, -0.01, 0], max: [0.11, 0.01, 0.3]}}
      grading: {uniform: {min_diameter: 0.0032, max_diameter: 0.0032}}
      count: 500
walls:
  - {name: box, material: steel, box: {min: [0, -1, 0], max: [0.11, 1, 0.31], faces: [xmin, xmax, zmin, zmax]}}
simulation: {duration: 0.01, plane_strain: true, seed: 11, global_damping: 0}
deposition: {kinetic_energy_per_particle: 1e-9, max_time: 2, check_interval: 0.01}
preparation:
  undercompaction: {target_porosity: 0.16, layers: 4, piston_speed: 5, decompression_speed: 0.05}

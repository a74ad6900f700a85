# soil_dem calibrate config/calibration/biaxial_friction_modulus.yaml --jobs 2 (docs/calibration.md)
# Two parameters, two targets: the grains' friction mu and Young's modulus E of biaxial_sand.yaml
# for a peak friction angle of 39 deg and E50 = 25 MPa at 100 kPa, on the small sample of
# biaxial_friction.yaml. The friction angle is set by mu, E50 by E (seed 001, docs/calibration.md);
# the tolerances are about the scatter of this small sample (docs/calibration.md, "Measured").
scene: ../scenes/biaxial_sand.yaml
test: biaxial
threads: 1
set:
  - particles.0.random.count=200
  - walls.0.box.max=[0.018,0.018,0.018]
  - particles.0.random.region.box.max=[0.0168,0.0168,0.0168]
  - labtest.confining_pressures=[100e3]
  - labtest.max_axial_strain=0.08
  - labtest.axial_strain_rate=2
parameters:
  - {name: mu, key: interactions.0.friction, min: 0.1, max: 0.8}
  - {name: E, key: materials.0.youngs_modulus, min: 1.0e7, max: 3.0e8, scale: log}
targets:
  - {property: phi_peak_deg, value: 39.0, tolerance: 1.5}
  - {property: e50_Pa, value: 25.0e6, tolerance: 2.5e6}
optimiser: {algorithm: LN_BOBYQA, max_evaluations: 30}

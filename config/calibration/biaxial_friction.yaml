# soil_dem calibrate config/calibration/biaxial_friction.yaml --jobs 2 (docs/calibration.md)
# The micro friction mu of biaxial_sand.yaml's grains that gives a peak friction angle of 33 deg
# at 100 kPa, on a small sample (200 grains in an 18 mm cell, loaded to 8 % axial strain) so
# that one evaluation takes seconds.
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
targets:
  - {property: phi_peak_deg, value: 33.0, tolerance: 0.3}
optimiser: {algorithm: LN_BOBYQA, max_evaluations: 10}

# soil_dem calibrate config/calibration/triaxial_torsional.yaml --jobs 2 (docs/calibration.md)
# Targets of two lab-test kinds in one calibration: the grains' friction mu that gives both a
# triaxial peak friction angle at 100 kPa and a torsional damping ratio at a shear strain
# amplitude of 0.3 %. The angle grows with mu, the damping ratio falls with it (seed 004,
# docs/lab-tests.md), so together they pin mu more firmly than either alone. Small samples (200
# grains in the triaxial cell, 150 in a 14 mm torsional cylinder, one amplitude) so that one
# evaluation (both tests at once) takes seconds. The targets are about what these samples give
# at mu = 0.5 (30.98 deg, D = 0.106; docs/calibration.md, "Two kinds at once").
tests:
  - name: triaxial
    kind: triaxial
    scene: ../scenes/triaxial_sand.yaml
    set:
      - particles.0.random.count=200
      - walls.0.box.max=[0.018,0.018,0.018]
      - particles.0.random.region.box.max=[0.0168,0.0168,0.0168]
      - labtest.confining_pressures=[100e3]
      - labtest.max_axial_strain=0.06
  - name: torsion
    kind: torsional_shear
    scene: ../scenes/torsional_shear_sand.yaml
    set:
      - particles.0.random.count=150
      - walls.0.cylinder.radius=0.007
      - particles.0.random.region.cylinder.radius=0.0058
      - particles.0.random.region.cylinder.height=0.0236
      - walls.2.plane.point=[0,0,0.0255]
      - materials.0.youngs_modulus=1e8
      - materials.1.youngs_modulus=1e8
      - materials.2.youngs_modulus=1e8
      - labtest.min_particles_across=5
      - labtest.vertical_stress=5e4
      - labtest.shear_strain_amplitudes=[3e-3]
      - labtest.frequency=100
      - labtest.cycles=2
      - labtest.servo.max_speed=1.0
      - labtest.consolidation.kinetic_ratio=1e-2
threads: 1
parameters:
  - {name: mu, key: interactions.0.friction, min: 0.2, max: 1.0}
targets:
  - {test: triaxial, property: phi_peak_deg, value: 31.0, tolerance: 0.5, confining_pressure: 100e3}
  - {test: torsion, property: damping_ratio, value: 0.105, tolerance: 0.01, shear_strain_amplitude: 3e-3}
optimiser: {algorithm: LN_BOBYQA, max_evaluations: 12}

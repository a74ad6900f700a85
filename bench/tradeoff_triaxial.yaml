# bench/tradeoff --study bench/tradeoff_triaxial.yaml: the lab-test workload of the trade study
# (docs/speed-accuracy.md#lab-test-workload): the drained triaxial test of triaxial_sand.yaml
# (1000 grains, 50 / 100 / 200 kPa), one knob at a time, against the scene as written and a
# second sample (another seed: the noise floor). The scene names its time step (0.2 of critical),
# so the presets' knobs are given explicitly. Coarse graining is left out: the cell holds about a
# dozen grains across, and 1.5x larger grains do not fit its insertion region (random insertion
# jams); softening 100 is in to show the guard stopping it.
scene: ../config/scenes/triaxial_sand.yaml
labtest: triaxial
runs:
  - {name: reference (0.2 of critical), set: []}
  - {name: seed 5, set: [simulation.seed=5]}
  - {name: time step 0.4, set: [simulation.time_step.fraction_of_critical=0.4]}
  - {name: "balanced knobs (0.35, softening 2)", set: [simulation.time_step.fraction_of_critical=0.35, simulation.softening=2]}
  - {name: "interactive knobs (0.35, softening 4)", set: [simulation.time_step.fraction_of_critical=0.35, simulation.softening=4]}
  - {name: softening 10, set: [simulation.softening=10]}
  - {name: softening 100, set: [simulation.softening=100]}

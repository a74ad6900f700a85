# bench/tradeoff's default study: the small dig, one knob at a time (docs/speed-accuracy.md).
# Each run is `soil_dem run SCENE --set ...`; the first is the reference, a run named "seed*"
# is the noise floor (another random bed, the same setting). `group` runs share a reference:
# the coarse-grained beds need a taller insertion region (the scene's jams at f = 1.5), so they
# are compared with f = 1 in that region. An entry's `threads` replaces --threads for that run.
scene: ../config/scenes/small_dig.yaml
runs:
  - {name: accurate, set: [simulation.preset=accurate]}
  - {name: seed 3, set: [simulation.preset=accurate, simulation.seed=3]}
  - {name: time step 0.4, set: [simulation.time_step.fraction_of_critical=0.4]}
  - {name: skin 2 mm, set: [simulation.skin=0.002]}
  - {name: skin 8 mm, set: [simulation.skin=0.008]}
  - {name: 2 threads, threads: 2, set: []}
  - {name: balanced, set: [simulation.preset=balanced]}
  - {name: softening 4, set: [simulation.softening=4]}
  - {name: interactive, set: [simulation.preset=interactive]}
  - {name: softening 20 at 0.35, set: [simulation.softening=20, simulation.time_step.fraction_of_critical=0.35]}
  - {name: tall region, group: coarse, set: ["particles.0.random.region.box.max=[6.2,0.62,0.45]"]}
  - {name: coarse graining 1.5, group: coarse,
     set: ["particles.0.random.region.box.max=[6.2,0.62,0.45]", simulation.coarse_graining=1.5]}
  - {name: coarse graining 2, group: coarse,
     set: ["particles.0.random.region.box.max=[6.2,0.62,0.45]", simulation.coarse_graining=2]}

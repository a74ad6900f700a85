# bench/tradeoff --study bench/tradeoff_sleep_small_dig.yaml: sleeping grains on the small dig
# (simulation.sleep, docs/speed-accuracy.md#sleeping-grains), against the accurate run and a
# second seed (the noise floor). Sleeping acts in the dig only; the deposition runs as before.
scene: ../config/scenes/small_dig.yaml
runs:
  - {name: accurate, set: [simulation.preset=accurate]}
  - {name: seed 3, set: [simulation.preset=accurate, simulation.seed=3]}
  - {name: sleep (defaults), set: [simulation.sleep.enabled=true]}
  - {name: sleep careful, set: [simulation.sleep.speed=0.002, simulation.sleep.rest_time=0.1,
                                simulation.sleep.tool_clearance=0.3]}
  - {name: sleep eager, set: [simulation.sleep.speed=0.02, simulation.sleep.rest_time=0.02,
                              simulation.sleep.tool_clearance=0.05]}
  - {name: balanced + sleep, set: [simulation.preset=balanced, simulation.sleep.enabled=true]}
  - {name: interactive + sleep, set: [simulation.preset=interactive, simulation.sleep.enabled=true]}

# bench/tradeoff --study bench/tradeoff_shape_small_dig.yaml: rolling resistance against clumps
# on the small dig (issue 15, docs/speed-accuracy.md). The reference is a bed of clumps (the
# built-in `equant` pebble: four overlapping spheres, Orosz et al. n.d.), the cheap stand-in
# spheres of the same grading with rolling resistance mu_r.
#
# Every run's bed is deposited apart from the dig (`bed` below): clumps' bounding spheres hold
# 2.7x their solid volume, so the scene's insertion region (solid fraction 0.35) cannot hold as
# much solid as clumps; every bed therefore falls from a region 2.4 m tall, without the bucket
# (it hangs over the bin at the start) and inside walls raised to 2.5 m. The spheres get the same
# protocol, so that the beds differ by the grain model only.
#
# Grading: the scene's 4550 spheres of 40-70 mm (uniform in diameter) in three thirds of 40-50,
# 50-60, 60-70 mm, each third as clumps of its volume-equivalent diameter (45.2, 55.2, 65.1 mm;
# the equant template's union volume is 0.2506 of its unit length cubed, equivalent diameter
# 0.7822): scale = d_eq / 0.7822. 4550 clumps, 18,200 member spheres, 1135 kg against the
# spheres' 1128 kg. The deposition ends at the same kinetic energy per grain (1e-4 J), i.e.
# 2.5e-5 J per member sphere for clumps.
scene: ../config/scenes/small_dig.yaml
bed: ["tools=[]", "outputs={}", "walls.0.box.max=[6.2,0.62,2.5]", deposition.max_time=4]
runs:
  - name: clumps
    bed: &clumps
      - deposition.kinetic_energy_per_particle=2.5e-5
      - "particles=[
          {clumps: {material: gravel, template: equant, scale: 0.08326, count: 1516,
                    region: {min: [4.7, -0.62, -0.40], max: [6.2, 0.62, 2.0]}}},
          {clumps: {material: gravel, template: equant, scale: 0.07051, count: 1517,
                    region: {min: [4.7, -0.62, -0.40], max: [6.2, 0.62, 2.0]}}},
          {clumps: {material: gravel, template: equant, scale: 0.05777, count: 1517,
                    region: {min: [4.7, -0.62, -0.40], max: [6.2, 0.62, 2.0]}}}]"
  - {name: seed 3 (clumps), bed: *clumps, set: [simulation.seed=3]}
  - name: spheres
    bed: &spheres ["particles.0.random.region.box.max=[6.2,0.62,2.0]"]
  - name: spheres, mu_r 0.1
    bed: *spheres
    set: [interactions.0.rolling_friction=0.1, interactions.1.rolling_friction=0.1,
          interactions.0.rolling_damping=0.3, interactions.1.rolling_damping=0.3]
  - name: spheres, mu_r 0.2
    bed: *spheres
    set: [interactions.0.rolling_friction=0.2, interactions.1.rolling_friction=0.2,
          interactions.0.rolling_damping=0.3, interactions.1.rolling_damping=0.3]
  - name: spheres, mu_r 0.4
    bed: *spheres
    set: [interactions.0.rolling_friction=0.4, interactions.1.rolling_friction=0.4,
          interactions.0.rolling_damping=0.3, interactions.1.rolling_damping=0.3]

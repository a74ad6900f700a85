# Work the bucket has done on the soil since the dig started (or the last ~reset), published by
# soil_dem_node on ~dig_energy at ~energy_rate ("Excavator buckets" n.d., sections 4.2-4.4;
# docs/references.md).
std_msgs/Header header              # stamp: simulated time
# F, tau: the bucket's load on the soil, the opposite of the soil's load on the bucket that
# ~bucket_wrench carries (contact forces only, no weight); v, omega: the bucket's twist.
float64 work                        # J, integral of F.v + tau.omega of the bucket on the soil
float64 power                       # W, F.v + tau.omega at the stamp
float64 excavated_solid_volume      # m^3, solid volume in the bucket now
float64 energy_per_solid_volume     # J/m^3, work / excavated_solid_volume (NaN while empty)
float64 energy_per_bulk_volume      # J/m^3, work / bulk volume in the bucket (NaN while empty or unmeasured)

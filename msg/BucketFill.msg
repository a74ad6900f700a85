# Soil in the bucket's cavity (the bucket mesh closed by its strike plane), published by
# soil_dem_node on ~bucket_fill at ~fill_rate. Volumes in m^3, mass in kg.
std_msgs/Header header        # stamp: simulated time; frame_id: the bucket link
int64 particle_count          # particles with their centre in the cavity
float64 mass                  # kg
float64 solid_volume          # m^3, sum of the particle volumes
float64 bulk_volume           # m^3, volume the soil occupies (solids and pores); NaN if not measured
float64 fill_ratio_struck     # bulk_volume / SAE J296 struck capacity of the bucket (-)
float64 fill_ratio_heaped     # bulk_volume / SAE J296 heaped capacity of the bucket (-)

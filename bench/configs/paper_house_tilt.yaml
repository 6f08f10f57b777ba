# bench/configs/paper_house.yaml plus the tilt search (report
# bench/reports/2026-12-14-imu-tilt): before each correction the scan picks
# the roll/pitch offset from the IMU's sample, on a 5 x 5 grid of 0.005 rad.
# Localizer settings for the paper experiment on simple_uneven_house with the
# terrain caster and a 0.05 m map (bench/reports/2026-12-14-terrain-0.05m):
# the built-in defaults, but each correction counts as 300 independent
# readings instead of 60. With a map this close to the world a stronger
# likelihood pays: the mesh oracle on route 5 went from 0.065 to 0.043 m mean,
# and the terrain runs on routes 4 and 5 from 0.047 / 0.056 to 0.043 / 0.050 m.
# On the 0.1 m map it did not help (the map's own error dominated).
init_error_x: 0.3
init_error_y: 0.3
init_error_yaw: 0.1
correction_sources:
  laser: {type: laser, effective_readings: 300}
  lidar: {type: pointcloud, effective_readings: 300, max_perception_distance: 30.0,
         max_readings: 0}  # the whole cloud, as when the report ran (the default caps at 15,000)
tilt_search_step: 0.005
# Pinned to the defaults of the time (they changed on 2026-12-17,
# bench/reports/2026-12-17-defaults) so the report's runs reproduce:
interpolate_ground: false
incidence_position_sigma: 0.0
incidence_tilt_sigma: 0.0

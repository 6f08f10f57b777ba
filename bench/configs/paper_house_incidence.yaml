# Since 2026-12-17 these values are the defaults (bench/reports/2026-12-17-defaults),
# but for the cloud cap (max_readings, 15,000 by default, pinned to 0 here);
# the file stays for the runs of the reports that name it.
# Localizer settings for the paper experiment on simple_uneven_house with the
# terrain caster and a 0.05 m map (report bench/reports/2026-12-14-incidence).
# bench/configs/paper_house_interp.yaml plus the incidence-aware beam model:
# a reading whose beam meets its surface at incidence theta is scored with
# sigma^2 = s^2 + (p^2 + (r t sin theta)^2) / cos^2 theta, p = 0.03 m, t = 0.02 rad
# (README, "Correction"). Particles take z and roll/pitch from the map and
# the IMU, a few cm and a few 0.01 rad off on the hills; the VLP-16's far
# ground returns meet the ground at 2-5 degrees, where that moves the
# expected range by decimetres. With the plain sigma those returns, not the
# house's walls, decided between particles on the open ground west of the
# house.
init_error_x: 0.3
init_error_y: 0.3
init_error_yaw: 0.1
correction_sources:
  laser: {type: laser, effective_readings: 100}
  lidar: {type: pointcloud, effective_readings: 300, max_perception_distance: 20.0,
         max_readings: 0}  # the whole cloud, as when the report ran (the default caps at 15,000)
tilt_search_step: 0.005
interpolate_ground: true
incidence_position_sigma: 0.03
incidence_tilt_sigma: 0.02

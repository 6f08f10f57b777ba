# Localizer settings for the paper experiment on simple_uneven_house with the
# terrain caster and a 0.05 m map (report bench/reports/2026-12-14-ground-interp).
# bench/configs/paper_house_tilt.yaml (the defaults, 0.3 m / 0.1 rad start,
# the tilt search) with three changes, each aimed at the cross-track
# excursions on the open slopes west of the house:
# - interpolate_ground: particles stand on the surface the terrain caster
#   traces, not on the nearest cell's height;
# - the 2D laser counts as 100 independent readings instead of 300: on a
#   slope its plane cuts the ground at grazing angles and its likelihood
#   jumps by hundreds from one 5 cm pose to the next;
# - the VLP-16 is used out to 20 m instead of the default 30 m: its farthest
#   returns fall on the hills at grazing angles, where the same jumps happen
#   (readings beyond 20 m count as "no return within 20 m").
init_error_x: 0.3
init_error_y: 0.3
init_error_yaw: 0.1
correction_sources:
  laser: {type: laser, effective_readings: 100}
  lidar: {type: pointcloud, effective_readings: 300, max_perception_distance: 20.0,
         max_readings: 0}  # the whole cloud, as when the report ran (the default caps at 15,000)
tilt_search_step: 0.005
interpolate_ground: true
# Pinned to the defaults of the time (they changed on 2026-12-17,
# bench/reports/2026-12-17-defaults) so the report's runs reproduce:
incidence_position_sigma: 0.0
incidence_tilt_sigma: 0.0

# A 6 x 6 m room with a 0.5 m round pillar at its centre.
# Drawn by make_maps.py.
image: circle_room.pgm
mode: trinary
resolution: 0.05
origin: [-3.0, -3.0, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
map_type: occupancy

# A 30 x 15 m warehouse, origin at its lower-left corner.
# Drawn by make_maps.py.
image: warehouse.pgm
mode: trinary
resolution: 0.05
origin: [0.0, 0.0, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.25

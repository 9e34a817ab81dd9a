# An 8 x 2 m corridor drawn along x, its origin turned 90 degrees.
# Drawn by make_maps.py.
image: rotated_corridor.pgm
mode: trinary
resolution: 0.05
origin: [0.0, 0.0, 1.5707963]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196

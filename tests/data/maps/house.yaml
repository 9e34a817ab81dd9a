# A 20 x 16 m flat; the living room spans x -9.5 .. 6, y -5 .. 7.5.
# Drawn by make_maps.py.
image: house.pgm
mode: trinary
resolution: 0.05
origin: [-10.0, -8.0, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196

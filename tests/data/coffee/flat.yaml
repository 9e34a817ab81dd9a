# A two-room flat: the kitchen, a wall with a doorway, and the living room where alice sits.
name: flat
map:
  rooms: [[0, 0, 8, 4]]
  walls: [[4, 0, 4, 1.5], [4, 2.6, 4, 4]]   # the doorway is y 1.5..2.6 at x = 4
robot:
  start: kitchen
waypoints:
  kitchen: [1.0, 1.0, 0.0]
  sofa: [5.8, 2.0, 0.0]
people:
  - id: alice
    position: [7.0, 2.0, 3.14]
    mood: positive
    understands:                  # matched before the built-in intents (no greeting by accident)
      take_cup: {say: "Thank you!", then: take_item}
simulation: {duration: 150}

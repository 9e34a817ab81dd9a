; Fragment 1 of 2: navigation, with a constant the other fragment uses.
(define (domain constants_navigation)
  (:requirements :strips :typing)
  (:types robot waypoint)
  (:constants dock - waypoint)
  (:predicates (robot_at ?r - robot ?w - waypoint))
  (:action move
    :parameters (?r - robot ?from ?to - waypoint)
    :precondition (robot_at ?r ?from)
    :effect (and (robot_at ?r ?to) (not (robot_at ?r ?from)))))

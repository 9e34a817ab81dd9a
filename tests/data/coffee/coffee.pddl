;; The coffee robot's own fragment: handing a cup to a person sitting at a waypoint.
;; Merged with topological_navigation (robot, waypoint and robot_at are declared in both).
(define (domain coffee)
  (:requirements :strips :typing)
  (:types robot waypoint person - object)
  (:predicates
    (robot_at ?r - robot ?wp - waypoint)
    (sits_at ?p - person ?wp - waypoint)
    (served ?p - person))

  ;; Offer the cup to ?p, sitting by ?wp, and wait until they take it.
  (:action hand_over
    :parameters (?r - robot ?wp - waypoint ?p - person)
    :precondition (and (robot_at ?r ?wp) (sits_at ?p ?wp))
    :effect (served ?p))
)

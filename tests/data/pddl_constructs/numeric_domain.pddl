; Numeric fluents: moving drains the battery, charging at a dock refills it.
(define (domain numeric)
  (:requirements :strips :typing :numeric-fluents)
  (:types robot room)
  (:predicates (robot_at ?r - robot ?x - room) (connected ?a ?b - room) (dock ?x - room))
  (:functions (battery ?r - robot) (cost ?a ?b - room))
  (:action move
    :parameters (?r - robot ?from ?to - room)
    :precondition (and (robot_at ?r ?from) (connected ?from ?to)
                       (>= (battery ?r) (cost ?from ?to)))
    :effect (and (not (robot_at ?r ?from)) (robot_at ?r ?to)
                 (decrease (battery ?r) (cost ?from ?to))))
  (:action charge
    :parameters (?r - robot ?x - room)
    :precondition (and (robot_at ?r ?x) (dock ?x) (< (battery ?r) 100))
    :effect (assign (battery ?r) 100)))

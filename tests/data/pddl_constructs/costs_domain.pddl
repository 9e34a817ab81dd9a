; Action costs: the lift is dearer than the stairs for one floor, cheaper for several.
(define (domain costs)
  (:requirements :strips :typing :action-costs)
  (:types robot floor)
  (:predicates (robot_at ?r - robot ?f - floor) (above ?a ?b - floor) (next ?a ?b - floor))
  (:functions (total-cost) - number)
  (:action stairs
    :parameters (?r - robot ?from ?to - floor)
    :precondition (and (robot_at ?r ?from) (next ?from ?to))
    :effect (and (not (robot_at ?r ?from)) (robot_at ?r ?to) (increase (total-cost) 3)))
  (:action lift
    :parameters (?r - robot ?from ?to - floor)
    :precondition (and (robot_at ?r ?from) (above ?to ?from))
    :effect (and (not (robot_at ?r ?from)) (robot_at ?r ?to) (increase (total-cost) 5))))

; PlanSys2's domain_2_error.pddl style: one ')' missing in the middle of the file.
(define (domain missing_paren)
  (:requirements :strips :typing)
  (:types robot room)
  (:predicates (robot_at ?r - robot ?x - room)
               (connected ?a ?b - room))
  (:action move
    :parameters (?r - robot ?from ?to - room)
    :precondition (and (robot_at ?r ?from) (connected ?from ?to)
    :effect (and (robot_at ?r ?to) (not (robot_at ?r ?from))))
  (:action wait
    :parameters (?r - robot)
    :precondition (and)
    :effect (and)))

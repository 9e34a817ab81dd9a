;; A lift with integer action costs (PDDL 3.1 :action-costs): travel between floors costs its
;; distance; a locked floor cannot be reached (a negative precondition).
(define (domain lift_costs)
  (:requirements :strips :typing :action-costs :negative-preconditions)
  (:types floor visitor)
  (:predicates (lift_at ?f - floor) (waiting ?v - visitor ?f - floor)
               (inside ?v - visitor) (arrived ?v - visitor ?f - floor) (locked ?f - floor))
  (:functions (total-cost) - number (travel_cost ?from ?to - floor) - number)
  (:action travel
    :parameters (?from ?to - floor)
    :precondition (and (lift_at ?from) (not (locked ?to)))
    :effect (and (not (lift_at ?from)) (lift_at ?to) (increase (total-cost) (travel_cost ?from ?to))))
  (:action board
    :parameters (?v - visitor ?f - floor)
    :precondition (and (lift_at ?f) (waiting ?v ?f))
    :effect (and (not (waiting ?v ?f)) (inside ?v) (increase (total-cost) 1)))
  (:action leave
    :parameters (?v - visitor ?f - floor)
    :precondition (and (lift_at ?f) (inside ?v))
    :effect (and (not (inside ?v)) (arrived ?v ?f) (increase (total-cost) 1))))

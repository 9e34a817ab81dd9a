; (either ...) parameter types, as IPC zenotravel writes them.
(define (domain either)
  (:requirements :strips :typing)
  (:types aircraft person - locatable
          locatable city)
  (:predicates (at ?x - (either person aircraft) ?c - city)
               (in ?p - person ?a - aircraft)
               (portal ?from ?to - city))
  (:action board
    :parameters (?p - person ?a - aircraft ?c - city)
    :precondition (and (at ?p ?c) (at ?a ?c))
    :effect (and (not (at ?p ?c)) (in ?p ?a)))
  (:action fly
    :parameters (?a - aircraft ?from ?to - city)
    :precondition (at ?a ?from)
    :effect (and (not (at ?a ?from)) (at ?a ?to)))
  (:action debark
    :parameters (?p - person ?a - aircraft ?c - city)
    :precondition (and (in ?p ?a) (at ?a ?c))
    :effect (and (not (in ?p ?a)) (at ?p ?c)))
  (:action teleport
    :parameters (?x - (either person aircraft) ?from ?to - city)
    :precondition (and (at ?x ?from) (portal ?from ?to))
    :effect (and (not (at ?x ?from)) (at ?x ?to))))

; A derived predicate: no installed engine plans these, so cogarch refuses it at load.
(define (domain derived)
  (:requirements :strips :typing :derived-predicates)
  (:types room)
  (:predicates (connected ?a ?b - room) (reachable ?a ?b - room))
  (:derived (reachable ?a ?b - room)
    (connected ?a ?b))
  (:action noop :parameters () :precondition (and) :effect (and)))

;; Where alice sits; the waypoints (kitchen, sofa) come from flat.yaml, not declared again.
(define (problem coffee_for_alice)
  (:domain coffee)
  (:objects alice - person)
  (:init (sits_at alice sofa)))

; Durative actions with a duration inequality and a conditional effect; the problem adds a
; timed initial literal (the door opens at time 10).
(define (domain temporal)
  (:requirements :strips :typing :durative-actions :duration-inequalities
                 :conditional-effects :timed-initial-literals :numeric-fluents)
  (:types robot room)
  (:predicates (robot_at ?r - robot ?x - room)
               (connected ?a ?b - room)
               (door_open ?a ?b - room)
               (lights_on ?x - room)
               (dark ?x - room))
  (:functions (distance ?a ?b - room))
  (:durative-action move
    :parameters (?r - robot ?from ?to - room)
    :duration (and (>= ?duration (distance ?from ?to)) (<= ?duration (* 2 (distance ?from ?to))))
    :condition (and (at start (robot_at ?r ?from)) (at start (connected ?from ?to))
                    (over all (door_open ?from ?to)))
    :effect (and (at start (not (robot_at ?r ?from))) (at end (robot_at ?r ?to))
                 (at end (when (dark ?to) (lights_on ?to))))))

;; A service robot that leaves its charger, drives between rooms (the duration follows the
;; distance and the robot's speed), greets each person once, and docks again. Temporal, typed,
;; numeric durations and a negative precondition (a person is greeted only once).
(define (domain service_robot)
  (:requirements :strips :typing :durative-actions :fluents :negative-preconditions)
  (:types robot room person)
  (:predicates
    (robot_at ?r - robot ?room - room)
    (docked ?r - robot)
    (undocked ?r - robot)
    (charger_in ?room - room)
    (person_in ?p - person ?room - room)
    (greeted ?p - person)
    (visited ?room - room))
  (:functions (distance ?from ?to - room) (speed ?r - robot))
  (:durative-action undock
    :parameters (?r - robot ?room - room)
    :duration (= ?duration 2)
    :condition (and (at start (docked ?r)) (over all (robot_at ?r ?room)))
    :effect (and (at start (not (docked ?r))) (at end (undocked ?r))))
  (:durative-action drive
    :parameters (?r - robot ?from ?to - room)
    :duration (= ?duration (/ (distance ?from ?to) (speed ?r)))
    :condition (and (at start (robot_at ?r ?from)) (over all (undocked ?r)))
    :effect (and (at start (not (robot_at ?r ?from)))
                 (at end (robot_at ?r ?to)) (at end (visited ?to))))
  (:durative-action greet
    :parameters (?r - robot ?p - person ?room - room)
    :duration (= ?duration 3)
    :condition (and (at start (not (greeted ?p))) (over all (robot_at ?r ?room))
                    (over all (person_in ?p ?room)))
    :effect (at end (greeted ?p)))
  (:durative-action dock
    :parameters (?r - robot ?room - room)
    :duration (= ?duration 3)
    :condition (and (at start (undocked ?r)) (over all (robot_at ?r ?room))
                    (over all (charger_in ?room)))
    :effect (and (at start (not (undocked ?r))) (at end (docked ?r)))))

;; Robots with two grippers carry parcels between rooms through closed doors. A door opens
;; only while its handle is held down, so holding the handle and pushing the door must run at
;; the same time: a temporal plan with overlapping actions.
(define (domain door_team)
  (:requirements :strips :typing :durative-actions)
  (:types robot room door parcel gripper)
  (:predicates
    (robot_in ?r - robot ?x - room)
    (parcel_in ?p - parcel ?x - room)
    (hand_free ?r - robot ?g - gripper)
    (holding ?r - robot ?p - parcel ?g - gripper)
    (door_between ?x ?y - room ?d - door)
    (closed ?d - door)
    (open ?d - door)
    (handle_down ?d - door))
  (:durative-action hold_handle
    :parameters (?r - robot ?x ?y - room ?d - door ?g - gripper)
    :duration (= ?duration 3)
    :condition (and (at start (hand_free ?r ?g)) (at start (closed ?d))
                    (over all (robot_in ?r ?x)) (over all (door_between ?x ?y ?d)))
    :effect (and (at start (not (hand_free ?r ?g))) (at start (handle_down ?d))
                 (at end (hand_free ?r ?g)) (at end (not (handle_down ?d)))))
  (:durative-action push_door
    :parameters (?r - robot ?x ?y - room ?d - door)
    :duration (= ?duration 2)
    :condition (and (at start (closed ?d)) (over all (handle_down ?d))
                    (over all (robot_in ?r ?x)) (over all (door_between ?x ?y ?d)))
    :effect (and (at start (not (closed ?d))) (at end (open ?d))))
  (:durative-action go_through
    :parameters (?r - robot ?x ?y - room ?d - door)
    :duration (= ?duration 1)
    :condition (and (at start (robot_in ?r ?x)) (over all (door_between ?x ?y ?d))
                    (over all (open ?d)))
    :effect (and (at start (not (robot_in ?r ?x))) (at end (robot_in ?r ?y))))
  (:durative-action pick
    :parameters (?r - robot ?p - parcel ?x - room ?g - gripper)
    :duration (= ?duration 1)
    :condition (and (at start (parcel_in ?p ?x)) (at start (hand_free ?r ?g))
                    (over all (robot_in ?r ?x)))
    :effect (and (at start (not (parcel_in ?p ?x))) (at start (not (hand_free ?r ?g)))
                 (at end (holding ?r ?p ?g))))
  (:durative-action drop
    :parameters (?r - robot ?p - parcel ?x - room ?g - gripper)
    :duration (= ?duration 1)
    :condition (and (at start (holding ?r ?p ?g)) (over all (robot_in ?r ?x)))
    :effect (and (at start (not (holding ?r ?p ?g))) (at end (parcel_in ?p ?x))
                 (at end (hand_free ?r ?g)))))

;; One robot, one door: it must hold the handle while it pushes the door open.
(define (problem one_door)
  (:domain door_team)
  (:objects tiago - robot left right - gripper lab corridor - room d1 - door box - parcel)
  (:init (robot_in tiago lab) (hand_free tiago left) (hand_free tiago right)
         (door_between lab corridor d1) (door_between corridor lab d1) (closed d1)
         (parcel_in box lab))
  (:goal (and (parcel_in box corridor))))

; The temporal domain's move with two routes to the kitchen: through the door (shorter) or
; round by the corridor. Closing the door while the robot goes through it breaks the move's
; over-all condition.
(define (problem patrol_1)
  (:domain temporal)
  (:objects tiago - robot hall kitchen corridor - room)
  (:init (robot_at tiago hall) (dark kitchen)
         (connected hall kitchen) (door_open hall kitchen) (= (distance hall kitchen) 5)
         (connected hall corridor) (door_open hall corridor) (= (distance hall corridor) 4)
         (connected corridor kitchen) (door_open corridor kitchen)
         (= (distance corridor kitchen) 4))
  (:goal (and (robot_at tiago kitchen))))

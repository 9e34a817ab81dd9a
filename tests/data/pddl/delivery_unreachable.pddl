;; The office is cut off (no connection leads to it): no plan reaches the goal.
(define (problem deliver_to_a_closed_office)
  (:domain delivery_navigation)
  (:objects tiago - robot
            kitchen hall office - room
            box - parcel)
  (:init (robot_at tiago kitchen)
         (connected kitchen hall) (connected hall kitchen)
         (parcel_at box kitchen)
         (= (battery tiago) 100))
  (:goal (and (parcel_at box office))))

;; Greet the two people in the flat and be back on the charger.
(define (problem greet_and_return)
  (:domain service_robot)
  (:objects tiago - robot
            hall kitchen office - room
            ana ben - person)
  (:init (robot_at tiago hall) (docked tiago) (charger_in hall)
         (person_in ana kitchen) (person_in ben office)
         (= (speed tiago) 0.5)
         (= (distance hall kitchen) 4) (= (distance kitchen hall) 4)
         (= (distance kitchen office) 3) (= (distance office kitchen) 3)
         (= (distance hall office) 6) (= (distance office hall) 6))
  (:goal (and (greeted ana) (greeted ben) (visited office) (docked tiago))))

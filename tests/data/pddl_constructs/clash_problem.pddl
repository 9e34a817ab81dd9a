(define (problem clash_1)
  (:domain clash)
  (:objects cart - cart
            robot - robot
            kitchen hall - location)
  (:init (robot_at robot hall) (cart_at cart kitchen))
  (:goal (and (cart_at cart hall))))

; A type and an object share a name (legal PDDL, as in IPC tidybot's `cart`).
(define (domain clash)
  (:requirements :strips :typing)
  (:types location cart robot)
  (:predicates (robot_at ?r - robot ?l - location)
               (cart_at ?c - cart ?l - location)
               (holding ?r - robot ?c - cart))
  (:action grab
    :parameters (?r - robot ?c - cart ?l - location)
    :precondition (and (robot_at ?r ?l) (cart_at ?c ?l))
    :effect (and (holding ?r ?c) (not (cart_at ?c ?l))))
  (:action move
    :parameters (?r - robot ?from ?to - location)
    :precondition (robot_at ?r ?from)
    :effect (and (robot_at ?r ?to) (not (robot_at ?r ?from))))
  (:action drop
    :parameters (?r - robot ?c - cart ?l - location)
    :precondition (and (robot_at ?r ?l) (holding ?r ?c))
    :effect (and (cart_at ?c ?l) (not (holding ?r ?c)))))

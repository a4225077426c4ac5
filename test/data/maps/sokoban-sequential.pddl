;; IPC 2008 Sokoban (sequential), as printed in the thesis, annex D.2.1: the IPC domain
;; without the :action-costs bookkeeping (the IPC file with costs is test/data/sokoban-ipc/domain.pddl).
(define (domain sokoban-sequential)
  (:requirements :typing)
  (:types thing location direction - object
          player stone - thing)
  (:predicates (clear ?l - location)
               (at ?t - thing ?l - location)
               (at-goal ?s - stone)
               (IS-GOAL ?l - location)
               (IS-NONGOAL ?l - location)
               (MOVE-DIR ?from ?to - location ?dir - direction))

  (:action move
   :parameters (?p - player ?from ?to - location ?dir - direction)
   :precondition (and (at ?p ?from)
                      (clear ?to)
                      (MOVE-DIR ?from ?to ?dir))
   :effect (and (not (at ?p ?from))
                (not (clear ?to))
                (at ?p ?to)
                (clear ?from)))

  (:action push-to-nongoal
   :parameters (?p - player ?s - stone
                ?ppos ?from ?to - location
                ?dir - direction)
   :precondition (and (at ?p ?ppos)
                      (at ?s ?from)
                      (clear ?to)
                      (MOVE-DIR ?ppos ?from ?dir)
                      (MOVE-DIR ?from ?to ?dir)
                      (IS-NONGOAL ?to))
   :effect (and (not (at ?p ?ppos))
                (not (at ?s ?from))
                (not (clear ?to))
                (at ?p ?from)
                (at ?s ?to)
                (clear ?ppos)
                (not (at-goal ?s))))

  (:action push-to-goal
   :parameters (?p - player ?s - stone
                ?ppos ?from ?to - location
                ?dir - direction)
   :precondition (and (at ?p ?ppos)
                      (at ?s ?from)
                      (clear ?to)
                      (MOVE-DIR ?ppos ?from ?dir)
                      (MOVE-DIR ?from ?to ?dir)
                      (IS-GOAL ?to))
   :effect (and (not (at ?p ?ppos))
                (not (at ?s ?from))
                (not (clear ?to))
                (at ?p ?from)
                (at ?s ?to)
                (clear ?ppos)
                (at-goal ?s))))

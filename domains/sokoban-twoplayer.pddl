;; The thesis's two-player Sokoban, annex D.2.2: the IPC domain plus big boxes (type big,
;; big-at, big-at-goal) that cover two adjacent cells and move only when two players, side
;; by side, push them together (push-big-to-goal, push-big-to-nongoal).
;; Transcribed as printed, with two changes besides the page-break artefacts of the PDF text
;; (a stray ')' inside push-to-nongoal's precondition, and the closing parentheses):
;; - the big pushes say that the second pusher does not stand in the box's first cell, nor
;;   the box's second cell in the first pusher's cell ((not (= ...)), hence :equality). No
;;   reachable state has that, but Fast Downward's translator, which grounds by relaxed
;;   reachability, cannot know it: it grounded 3480 operators for the three-robot map, 2970
;;   of them such pushes, and now 2022, in half the time (docs/pelea.md). Saying that the two
;;   pushers differ as well would leave 1500, but it gave the translator mutex groups that
;;   made SymK's search 5-40 times slower.
(define (domain sokoban-twoplayer)
  (:requirements :typing :equality)
  (:types thing location direction - object
          player stone big - thing)
  (:predicates (clear ?l - location)
               (at ?t - thing ?l - location)
               (at-goal ?s - stone)
               (IS-GOAL ?l - location)
               (IS-NONGOAL ?l - location)
               (MOVE-DIR ?from ?to - location ?dir - direction)
               (big-at ?b - big ?l - location)
               (big-at-goal ?b - big))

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
                (at-goal ?s)))

  (:action push-big-to-nongoal
   :parameters (?p1 ?p2 - player ?b - big
                ?ppos1 ?ppos2 ?from1 ?from2 ?to1 ?to2 - location
                ?dir ?dir2 - direction)
   :precondition (and (at ?p1 ?ppos1)
                      (at ?p2 ?ppos2)
                      (not (= ?ppos2 ?from1))
                      (not (= ?ppos1 ?from2))
                      (MOVE-DIR ?ppos1 ?ppos2 ?dir2)
                      (big-at ?b ?from1)
                      (big-at ?b ?from2)
                      (clear ?to1)
                      (clear ?to2)
                      (MOVE-DIR ?ppos1 ?from1 ?dir)
                      (MOVE-DIR ?from1 ?to1 ?dir)
                      (MOVE-DIR ?ppos2 ?from2 ?dir)
                      (MOVE-DIR ?from2 ?to2 ?dir)
                      (IS-NONGOAL ?to1)
                      (IS-NONGOAL ?to2))
   :effect (and (not (at ?p1 ?ppos1))
                (not (at ?p2 ?ppos2))
                (not (big-at ?b ?from1))
                (not (big-at ?b ?from2))
                (not (clear ?to1))
                (not (clear ?to2))
                (at ?p1 ?from1)
                (at ?p2 ?from2)
                (big-at ?b ?to1)
                (big-at ?b ?to2)
                (clear ?ppos1)
                (clear ?ppos2)
                (not (big-at-goal ?b))))

  (:action push-big-to-goal
   :parameters (?p1 ?p2 - player ?b - big
                ?ppos1 ?ppos2 ?from1 ?from2 ?to1 ?to2 - location
                ?dir ?dir2 - direction)
   :precondition (and (at ?p1 ?ppos1)
                      (at ?p2 ?ppos2)
                      (not (= ?ppos2 ?from1))
                      (not (= ?ppos1 ?from2))
                      (MOVE-DIR ?ppos1 ?ppos2 ?dir2)
                      (big-at ?b ?from1)
                      (big-at ?b ?from2)
                      (clear ?to1)
                      (clear ?to2)
                      (MOVE-DIR ?ppos1 ?from1 ?dir)
                      (MOVE-DIR ?from1 ?to1 ?dir)
                      (MOVE-DIR ?ppos2 ?from2 ?dir)
                      (MOVE-DIR ?from2 ?to2 ?dir)
                      (IS-GOAL ?to1)
                      (IS-GOAL ?to2))
   :effect (and (not (at ?p1 ?ppos1))
                (not (at ?p2 ?ppos2))
                (not (big-at ?b ?from1))
                (not (big-at ?b ?from2))
                (not (clear ?to1))
                (not (clear ?to2))
                (at ?p1 ?from1)
                (at ?p2 ?from2)
                (big-at ?b ?to1)
                (big-at ?b ?to2)
                (clear ?ppos1)
                (clear ?ppos2)
                (big-at-goal ?b))))

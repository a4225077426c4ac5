;; Experiment 1 (thesis 4.3.2.1): one robot fetches both stones and pushes them onto the two
;; goals below its start cell.
;;
;; #########
;; #   @   #
;; #   .   #
;; # $ . $ #
;; #       #
;; #########
;;
;; Start: player-01 pos-5-2, stone-01 pos-3-4, stone-02 pos-7-4
;; Legend: # wall, @ player (+ on goal), $ stone (* on goal), . goal, B big box cell (X on
;;   goal)
(define (problem experiment-1)
  (:domain sokoban-sequential)
  (:objects
    dir-down - direction
    dir-left - direction
    dir-right - direction
    dir-up - direction
    player-01 - player
    pos-1-1 - location
    pos-1-2 - location
    pos-1-3 - location
    pos-1-4 - location
    pos-1-5 - location
    pos-1-6 - location
    pos-2-1 - location
    pos-2-2 - location
    pos-2-3 - location
    pos-2-4 - location
    pos-2-5 - location
    pos-2-6 - location
    pos-3-1 - location
    pos-3-2 - location
    pos-3-3 - location
    pos-3-4 - location
    pos-3-5 - location
    pos-3-6 - location
    pos-4-1 - location
    pos-4-2 - location
    pos-4-3 - location
    pos-4-4 - location
    pos-4-5 - location
    pos-4-6 - location
    pos-5-1 - location
    pos-5-2 - location
    pos-5-3 - location
    pos-5-4 - location
    pos-5-5 - location
    pos-5-6 - location
    pos-6-1 - location
    pos-6-2 - location
    pos-6-3 - location
    pos-6-4 - location
    pos-6-5 - location
    pos-6-6 - location
    pos-7-1 - location
    pos-7-2 - location
    pos-7-3 - location
    pos-7-4 - location
    pos-7-5 - location
    pos-7-6 - location
    pos-8-1 - location
    pos-8-2 - location
    pos-8-3 - location
    pos-8-4 - location
    pos-8-5 - location
    pos-8-6 - location
    pos-9-1 - location
    pos-9-2 - location
    pos-9-3 - location
    pos-9-4 - location
    pos-9-5 - location
    pos-9-6 - location
    stone-01 - stone
    stone-02 - stone)
  (:init
    (is-goal pos-5-3)
    (is-goal pos-5-4)
    (is-nongoal pos-1-1)
    (is-nongoal pos-1-2)
    (is-nongoal pos-1-3)
    (is-nongoal pos-1-4)
    (is-nongoal pos-1-5)
    (is-nongoal pos-1-6)
    (is-nongoal pos-2-1)
    (is-nongoal pos-2-2)
    (is-nongoal pos-2-3)
    (is-nongoal pos-2-4)
    (is-nongoal pos-2-5)
    (is-nongoal pos-2-6)
    (is-nongoal pos-3-1)
    (is-nongoal pos-3-2)
    (is-nongoal pos-3-3)
    (is-nongoal pos-3-4)
    (is-nongoal pos-3-5)
    (is-nongoal pos-3-6)
    (is-nongoal pos-4-1)
    (is-nongoal pos-4-2)
    (is-nongoal pos-4-3)
    (is-nongoal pos-4-4)
    (is-nongoal pos-4-5)
    (is-nongoal pos-4-6)
    (is-nongoal pos-5-1)
    (is-nongoal pos-5-2)
    (is-nongoal pos-5-5)
    (is-nongoal pos-5-6)
    (is-nongoal pos-6-1)
    (is-nongoal pos-6-2)
    (is-nongoal pos-6-3)
    (is-nongoal pos-6-4)
    (is-nongoal pos-6-5)
    (is-nongoal pos-6-6)
    (is-nongoal pos-7-1)
    (is-nongoal pos-7-2)
    (is-nongoal pos-7-3)
    (is-nongoal pos-7-4)
    (is-nongoal pos-7-5)
    (is-nongoal pos-7-6)
    (is-nongoal pos-8-1)
    (is-nongoal pos-8-2)
    (is-nongoal pos-8-3)
    (is-nongoal pos-8-4)
    (is-nongoal pos-8-5)
    (is-nongoal pos-8-6)
    (is-nongoal pos-9-1)
    (is-nongoal pos-9-2)
    (is-nongoal pos-9-3)
    (is-nongoal pos-9-4)
    (is-nongoal pos-9-5)
    (is-nongoal pos-9-6)
    (move-dir pos-2-2 pos-2-3 dir-down)
    (move-dir pos-2-2 pos-3-2 dir-right)
    (move-dir pos-2-3 pos-2-4 dir-down)
    (move-dir pos-2-3 pos-3-3 dir-right)
    (move-dir pos-2-3 pos-2-2 dir-up)
    (move-dir pos-2-4 pos-2-5 dir-down)
    (move-dir pos-2-4 pos-3-4 dir-right)
    (move-dir pos-2-4 pos-2-3 dir-up)
    (move-dir pos-2-5 pos-3-5 dir-right)
    (move-dir pos-2-5 pos-2-4 dir-up)
    (move-dir pos-3-2 pos-3-3 dir-down)
    (move-dir pos-3-2 pos-2-2 dir-left)
    (move-dir pos-3-2 pos-4-2 dir-right)
    (move-dir pos-3-3 pos-3-4 dir-down)
    (move-dir pos-3-3 pos-2-3 dir-left)
    (move-dir pos-3-3 pos-4-3 dir-right)
    (move-dir pos-3-3 pos-3-2 dir-up)
    (move-dir pos-3-4 pos-3-5 dir-down)
    (move-dir pos-3-4 pos-2-4 dir-left)
    (move-dir pos-3-4 pos-4-4 dir-right)
    (move-dir pos-3-4 pos-3-3 dir-up)
    (move-dir pos-3-5 pos-2-5 dir-left)
    (move-dir pos-3-5 pos-4-5 dir-right)
    (move-dir pos-3-5 pos-3-4 dir-up)
    (move-dir pos-4-2 pos-4-3 dir-down)
    (move-dir pos-4-2 pos-3-2 dir-left)
    (move-dir pos-4-2 pos-5-2 dir-right)
    (move-dir pos-4-3 pos-4-4 dir-down)
    (move-dir pos-4-3 pos-3-3 dir-left)
    (move-dir pos-4-3 pos-5-3 dir-right)
    (move-dir pos-4-3 pos-4-2 dir-up)
    (move-dir pos-4-4 pos-4-5 dir-down)
    (move-dir pos-4-4 pos-3-4 dir-left)
    (move-dir pos-4-4 pos-5-4 dir-right)
    (move-dir pos-4-4 pos-4-3 dir-up)
    (move-dir pos-4-5 pos-3-5 dir-left)
    (move-dir pos-4-5 pos-5-5 dir-right)
    (move-dir pos-4-5 pos-4-4 dir-up)
    (move-dir pos-5-2 pos-5-3 dir-down)
    (move-dir pos-5-2 pos-4-2 dir-left)
    (move-dir pos-5-2 pos-6-2 dir-right)
    (move-dir pos-5-3 pos-5-4 dir-down)
    (move-dir pos-5-3 pos-4-3 dir-left)
    (move-dir pos-5-3 pos-6-3 dir-right)
    (move-dir pos-5-3 pos-5-2 dir-up)
    (move-dir pos-5-4 pos-5-5 dir-down)
    (move-dir pos-5-4 pos-4-4 dir-left)
    (move-dir pos-5-4 pos-6-4 dir-right)
    (move-dir pos-5-4 pos-5-3 dir-up)
    (move-dir pos-5-5 pos-4-5 dir-left)
    (move-dir pos-5-5 pos-6-5 dir-right)
    (move-dir pos-5-5 pos-5-4 dir-up)
    (move-dir pos-6-2 pos-6-3 dir-down)
    (move-dir pos-6-2 pos-5-2 dir-left)
    (move-dir pos-6-2 pos-7-2 dir-right)
    (move-dir pos-6-3 pos-6-4 dir-down)
    (move-dir pos-6-3 pos-5-3 dir-left)
    (move-dir pos-6-3 pos-7-3 dir-right)
    (move-dir pos-6-3 pos-6-2 dir-up)
    (move-dir pos-6-4 pos-6-5 dir-down)
    (move-dir pos-6-4 pos-5-4 dir-left)
    (move-dir pos-6-4 pos-7-4 dir-right)
    (move-dir pos-6-4 pos-6-3 dir-up)
    (move-dir pos-6-5 pos-5-5 dir-left)
    (move-dir pos-6-5 pos-7-5 dir-right)
    (move-dir pos-6-5 pos-6-4 dir-up)
    (move-dir pos-7-2 pos-7-3 dir-down)
    (move-dir pos-7-2 pos-6-2 dir-left)
    (move-dir pos-7-2 pos-8-2 dir-right)
    (move-dir pos-7-3 pos-7-4 dir-down)
    (move-dir pos-7-3 pos-6-3 dir-left)
    (move-dir pos-7-3 pos-8-3 dir-right)
    (move-dir pos-7-3 pos-7-2 dir-up)
    (move-dir pos-7-4 pos-7-5 dir-down)
    (move-dir pos-7-4 pos-6-4 dir-left)
    (move-dir pos-7-4 pos-8-4 dir-right)
    (move-dir pos-7-4 pos-7-3 dir-up)
    (move-dir pos-7-5 pos-6-5 dir-left)
    (move-dir pos-7-5 pos-8-5 dir-right)
    (move-dir pos-7-5 pos-7-4 dir-up)
    (move-dir pos-8-2 pos-8-3 dir-down)
    (move-dir pos-8-2 pos-7-2 dir-left)
    (move-dir pos-8-3 pos-8-4 dir-down)
    (move-dir pos-8-3 pos-7-3 dir-left)
    (move-dir pos-8-3 pos-8-2 dir-up)
    (move-dir pos-8-4 pos-8-5 dir-down)
    (move-dir pos-8-4 pos-7-4 dir-left)
    (move-dir pos-8-4 pos-8-3 dir-up)
    (move-dir pos-8-5 pos-7-5 dir-left)
    (move-dir pos-8-5 pos-8-4 dir-up)
    (at player-01 pos-5-2)
    (at stone-01 pos-3-4)
    (at stone-02 pos-7-4)
    (clear pos-2-2)
    (clear pos-2-3)
    (clear pos-2-4)
    (clear pos-2-5)
    (clear pos-3-2)
    (clear pos-3-3)
    (clear pos-3-5)
    (clear pos-4-2)
    (clear pos-4-3)
    (clear pos-4-4)
    (clear pos-4-5)
    (clear pos-5-3)
    (clear pos-5-4)
    (clear pos-5-5)
    (clear pos-6-2)
    (clear pos-6-3)
    (clear pos-6-4)
    (clear pos-6-5)
    (clear pos-7-2)
    (clear pos-7-3)
    (clear pos-7-5)
    (clear pos-8-2)
    (clear pos-8-3)
    (clear pos-8-4)
    (clear pos-8-5))
  (:goal (and
    (at-goal stone-01)
    (at-goal stone-02))))

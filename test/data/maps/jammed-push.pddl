;; A push that jams: an unknown obstacle in pos-5-4 (the test adds it: extra_walls) stops the
;; stone; the stone must go round
;;
;; ########
;; #      #
;; #      #
;; # @$  .#
;; #      #
;; #      #
;; ########
;;
;; Start: player-01 pos-3-4, stone-01 pos-4-4
;; Legend: # wall, @ player (+ on goal), $ stone (* on goal), . goal, B big box cell (X on
;;   goal)
(define (problem jammed-push)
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
    pos-1-7 - location
    pos-2-1 - location
    pos-2-2 - location
    pos-2-3 - location
    pos-2-4 - location
    pos-2-5 - location
    pos-2-6 - location
    pos-2-7 - location
    pos-3-1 - location
    pos-3-2 - location
    pos-3-3 - location
    pos-3-4 - location
    pos-3-5 - location
    pos-3-6 - location
    pos-3-7 - location
    pos-4-1 - location
    pos-4-2 - location
    pos-4-3 - location
    pos-4-4 - location
    pos-4-5 - location
    pos-4-6 - location
    pos-4-7 - location
    pos-5-1 - location
    pos-5-2 - location
    pos-5-3 - location
    pos-5-4 - location
    pos-5-5 - location
    pos-5-6 - location
    pos-5-7 - location
    pos-6-1 - location
    pos-6-2 - location
    pos-6-3 - location
    pos-6-4 - location
    pos-6-5 - location
    pos-6-6 - location
    pos-6-7 - location
    pos-7-1 - location
    pos-7-2 - location
    pos-7-3 - location
    pos-7-4 - location
    pos-7-5 - location
    pos-7-6 - location
    pos-7-7 - location
    pos-8-1 - location
    pos-8-2 - location
    pos-8-3 - location
    pos-8-4 - location
    pos-8-5 - location
    pos-8-6 - location
    pos-8-7 - location
    stone-01 - stone)
  (:init
    (is-goal pos-7-4)
    (is-nongoal pos-1-1)
    (is-nongoal pos-1-2)
    (is-nongoal pos-1-3)
    (is-nongoal pos-1-4)
    (is-nongoal pos-1-5)
    (is-nongoal pos-1-6)
    (is-nongoal pos-1-7)
    (is-nongoal pos-2-1)
    (is-nongoal pos-2-2)
    (is-nongoal pos-2-3)
    (is-nongoal pos-2-4)
    (is-nongoal pos-2-5)
    (is-nongoal pos-2-6)
    (is-nongoal pos-2-7)
    (is-nongoal pos-3-1)
    (is-nongoal pos-3-2)
    (is-nongoal pos-3-3)
    (is-nongoal pos-3-4)
    (is-nongoal pos-3-5)
    (is-nongoal pos-3-6)
    (is-nongoal pos-3-7)
    (is-nongoal pos-4-1)
    (is-nongoal pos-4-2)
    (is-nongoal pos-4-3)
    (is-nongoal pos-4-4)
    (is-nongoal pos-4-5)
    (is-nongoal pos-4-6)
    (is-nongoal pos-4-7)
    (is-nongoal pos-5-1)
    (is-nongoal pos-5-2)
    (is-nongoal pos-5-3)
    (is-nongoal pos-5-4)
    (is-nongoal pos-5-5)
    (is-nongoal pos-5-6)
    (is-nongoal pos-5-7)
    (is-nongoal pos-6-1)
    (is-nongoal pos-6-2)
    (is-nongoal pos-6-3)
    (is-nongoal pos-6-4)
    (is-nongoal pos-6-5)
    (is-nongoal pos-6-6)
    (is-nongoal pos-6-7)
    (is-nongoal pos-7-1)
    (is-nongoal pos-7-2)
    (is-nongoal pos-7-3)
    (is-nongoal pos-7-5)
    (is-nongoal pos-7-6)
    (is-nongoal pos-7-7)
    (is-nongoal pos-8-1)
    (is-nongoal pos-8-2)
    (is-nongoal pos-8-3)
    (is-nongoal pos-8-4)
    (is-nongoal pos-8-5)
    (is-nongoal pos-8-6)
    (is-nongoal pos-8-7)
    (move-dir pos-2-2 pos-2-3 dir-down)
    (move-dir pos-2-2 pos-3-2 dir-right)
    (move-dir pos-2-3 pos-2-4 dir-down)
    (move-dir pos-2-3 pos-3-3 dir-right)
    (move-dir pos-2-3 pos-2-2 dir-up)
    (move-dir pos-2-4 pos-2-5 dir-down)
    (move-dir pos-2-4 pos-3-4 dir-right)
    (move-dir pos-2-4 pos-2-3 dir-up)
    (move-dir pos-2-5 pos-2-6 dir-down)
    (move-dir pos-2-5 pos-3-5 dir-right)
    (move-dir pos-2-5 pos-2-4 dir-up)
    (move-dir pos-2-6 pos-3-6 dir-right)
    (move-dir pos-2-6 pos-2-5 dir-up)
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
    (move-dir pos-3-5 pos-3-6 dir-down)
    (move-dir pos-3-5 pos-2-5 dir-left)
    (move-dir pos-3-5 pos-4-5 dir-right)
    (move-dir pos-3-5 pos-3-4 dir-up)
    (move-dir pos-3-6 pos-2-6 dir-left)
    (move-dir pos-3-6 pos-4-6 dir-right)
    (move-dir pos-3-6 pos-3-5 dir-up)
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
    (move-dir pos-4-5 pos-4-6 dir-down)
    (move-dir pos-4-5 pos-3-5 dir-left)
    (move-dir pos-4-5 pos-5-5 dir-right)
    (move-dir pos-4-5 pos-4-4 dir-up)
    (move-dir pos-4-6 pos-3-6 dir-left)
    (move-dir pos-4-6 pos-5-6 dir-right)
    (move-dir pos-4-6 pos-4-5 dir-up)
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
    (move-dir pos-5-5 pos-5-6 dir-down)
    (move-dir pos-5-5 pos-4-5 dir-left)
    (move-dir pos-5-5 pos-6-5 dir-right)
    (move-dir pos-5-5 pos-5-4 dir-up)
    (move-dir pos-5-6 pos-4-6 dir-left)
    (move-dir pos-5-6 pos-6-6 dir-right)
    (move-dir pos-5-6 pos-5-5 dir-up)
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
    (move-dir pos-6-5 pos-6-6 dir-down)
    (move-dir pos-6-5 pos-5-5 dir-left)
    (move-dir pos-6-5 pos-7-5 dir-right)
    (move-dir pos-6-5 pos-6-4 dir-up)
    (move-dir pos-6-6 pos-5-6 dir-left)
    (move-dir pos-6-6 pos-7-6 dir-right)
    (move-dir pos-6-6 pos-6-5 dir-up)
    (move-dir pos-7-2 pos-7-3 dir-down)
    (move-dir pos-7-2 pos-6-2 dir-left)
    (move-dir pos-7-3 pos-7-4 dir-down)
    (move-dir pos-7-3 pos-6-3 dir-left)
    (move-dir pos-7-3 pos-7-2 dir-up)
    (move-dir pos-7-4 pos-7-5 dir-down)
    (move-dir pos-7-4 pos-6-4 dir-left)
    (move-dir pos-7-4 pos-7-3 dir-up)
    (move-dir pos-7-5 pos-7-6 dir-down)
    (move-dir pos-7-5 pos-6-5 dir-left)
    (move-dir pos-7-5 pos-7-4 dir-up)
    (move-dir pos-7-6 pos-6-6 dir-left)
    (move-dir pos-7-6 pos-7-5 dir-up)
    (at player-01 pos-3-4)
    (at stone-01 pos-4-4)
    (clear pos-2-2)
    (clear pos-2-3)
    (clear pos-2-4)
    (clear pos-2-5)
    (clear pos-2-6)
    (clear pos-3-2)
    (clear pos-3-3)
    (clear pos-3-5)
    (clear pos-3-6)
    (clear pos-4-2)
    (clear pos-4-3)
    (clear pos-4-5)
    (clear pos-4-6)
    (clear pos-5-2)
    (clear pos-5-3)
    (clear pos-5-4)
    (clear pos-5-5)
    (clear pos-5-6)
    (clear pos-6-2)
    (clear pos-6-3)
    (clear pos-6-4)
    (clear pos-6-5)
    (clear pos-6-6)
    (clear pos-7-2)
    (clear pos-7-3)
    (clear pos-7-4)
    (clear pos-7-5)
    (clear pos-7-6))
  (:goal (and
    (at-goal stone-01))))

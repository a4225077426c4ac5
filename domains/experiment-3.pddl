;; Experiment 3 (thesis 4.3.2.3): player-01 pushes away the stone that locks player-02 in; both
;; push the big box down into its bay to open the corridor; player-02 pushes the last stone
;; onto its goal.
;;
;; #############
;; #####   #####
;; #.  $@BB  $.#
;; ####@#..#####
;; #############
;;
;; Start: player-01 pos-6-3, player-02 pos-5-4, stone-01 pos-5-3, stone-02 pos-11-3, big-01
;;   pos-7-3+pos-8-3
;; Legend: # wall, @ player (+ on goal), $ stone (* on goal), . goal, B big box cell (X on
;;   goal)
(define (problem experiment-3)
  (:domain sokoban-twoplayer)
  (:objects
    dir-down - direction
    dir-left - direction
    dir-right - direction
    dir-up - direction
    player-01 - player
    player-02 - player
    pos-1-1 - location
    pos-1-2 - location
    pos-1-3 - location
    pos-1-4 - location
    pos-1-5 - location
    pos-2-1 - location
    pos-2-2 - location
    pos-2-3 - location
    pos-2-4 - location
    pos-2-5 - location
    pos-3-1 - location
    pos-3-2 - location
    pos-3-3 - location
    pos-3-4 - location
    pos-3-5 - location
    pos-4-1 - location
    pos-4-2 - location
    pos-4-3 - location
    pos-4-4 - location
    pos-4-5 - location
    pos-5-1 - location
    pos-5-2 - location
    pos-5-3 - location
    pos-5-4 - location
    pos-5-5 - location
    pos-6-1 - location
    pos-6-2 - location
    pos-6-3 - location
    pos-6-4 - location
    pos-6-5 - location
    pos-7-1 - location
    pos-7-2 - location
    pos-7-3 - location
    pos-7-4 - location
    pos-7-5 - location
    pos-8-1 - location
    pos-8-2 - location
    pos-8-3 - location
    pos-8-4 - location
    pos-8-5 - location
    pos-9-1 - location
    pos-9-2 - location
    pos-9-3 - location
    pos-9-4 - location
    pos-9-5 - location
    pos-10-1 - location
    pos-10-2 - location
    pos-10-3 - location
    pos-10-4 - location
    pos-10-5 - location
    pos-11-1 - location
    pos-11-2 - location
    pos-11-3 - location
    pos-11-4 - location
    pos-11-5 - location
    pos-12-1 - location
    pos-12-2 - location
    pos-12-3 - location
    pos-12-4 - location
    pos-12-5 - location
    pos-13-1 - location
    pos-13-2 - location
    pos-13-3 - location
    pos-13-4 - location
    pos-13-5 - location
    stone-01 - stone
    stone-02 - stone
    big-01 - big)
  (:init
    (is-goal pos-2-3)
    (is-goal pos-7-4)
    (is-goal pos-8-4)
    (is-goal pos-12-3)
    (is-nongoal pos-1-1)
    (is-nongoal pos-1-2)
    (is-nongoal pos-1-3)
    (is-nongoal pos-1-4)
    (is-nongoal pos-1-5)
    (is-nongoal pos-2-1)
    (is-nongoal pos-2-2)
    (is-nongoal pos-2-4)
    (is-nongoal pos-2-5)
    (is-nongoal pos-3-1)
    (is-nongoal pos-3-2)
    (is-nongoal pos-3-3)
    (is-nongoal pos-3-4)
    (is-nongoal pos-3-5)
    (is-nongoal pos-4-1)
    (is-nongoal pos-4-2)
    (is-nongoal pos-4-3)
    (is-nongoal pos-4-4)
    (is-nongoal pos-4-5)
    (is-nongoal pos-5-1)
    (is-nongoal pos-5-2)
    (is-nongoal pos-5-3)
    (is-nongoal pos-5-4)
    (is-nongoal pos-5-5)
    (is-nongoal pos-6-1)
    (is-nongoal pos-6-2)
    (is-nongoal pos-6-3)
    (is-nongoal pos-6-4)
    (is-nongoal pos-6-5)
    (is-nongoal pos-7-1)
    (is-nongoal pos-7-2)
    (is-nongoal pos-7-3)
    (is-nongoal pos-7-5)
    (is-nongoal pos-8-1)
    (is-nongoal pos-8-2)
    (is-nongoal pos-8-3)
    (is-nongoal pos-8-5)
    (is-nongoal pos-9-1)
    (is-nongoal pos-9-2)
    (is-nongoal pos-9-3)
    (is-nongoal pos-9-4)
    (is-nongoal pos-9-5)
    (is-nongoal pos-10-1)
    (is-nongoal pos-10-2)
    (is-nongoal pos-10-3)
    (is-nongoal pos-10-4)
    (is-nongoal pos-10-5)
    (is-nongoal pos-11-1)
    (is-nongoal pos-11-2)
    (is-nongoal pos-11-3)
    (is-nongoal pos-11-4)
    (is-nongoal pos-11-5)
    (is-nongoal pos-12-1)
    (is-nongoal pos-12-2)
    (is-nongoal pos-12-4)
    (is-nongoal pos-12-5)
    (is-nongoal pos-13-1)
    (is-nongoal pos-13-2)
    (is-nongoal pos-13-3)
    (is-nongoal pos-13-4)
    (is-nongoal pos-13-5)
    (move-dir pos-2-3 pos-3-3 dir-right)
    (move-dir pos-3-3 pos-2-3 dir-left)
    (move-dir pos-3-3 pos-4-3 dir-right)
    (move-dir pos-4-3 pos-3-3 dir-left)
    (move-dir pos-4-3 pos-5-3 dir-right)
    (move-dir pos-5-3 pos-5-4 dir-down)
    (move-dir pos-5-3 pos-4-3 dir-left)
    (move-dir pos-5-3 pos-6-3 dir-right)
    (move-dir pos-5-4 pos-5-3 dir-up)
    (move-dir pos-6-2 pos-6-3 dir-down)
    (move-dir pos-6-2 pos-7-2 dir-right)
    (move-dir pos-6-3 pos-5-3 dir-left)
    (move-dir pos-6-3 pos-7-3 dir-right)
    (move-dir pos-6-3 pos-6-2 dir-up)
    (move-dir pos-7-2 pos-7-3 dir-down)
    (move-dir pos-7-2 pos-6-2 dir-left)
    (move-dir pos-7-2 pos-8-2 dir-right)
    (move-dir pos-7-3 pos-7-4 dir-down)
    (move-dir pos-7-3 pos-6-3 dir-left)
    (move-dir pos-7-3 pos-8-3 dir-right)
    (move-dir pos-7-3 pos-7-2 dir-up)
    (move-dir pos-7-4 pos-8-4 dir-right)
    (move-dir pos-7-4 pos-7-3 dir-up)
    (move-dir pos-8-2 pos-8-3 dir-down)
    (move-dir pos-8-2 pos-7-2 dir-left)
    (move-dir pos-8-3 pos-8-4 dir-down)
    (move-dir pos-8-3 pos-7-3 dir-left)
    (move-dir pos-8-3 pos-9-3 dir-right)
    (move-dir pos-8-3 pos-8-2 dir-up)
    (move-dir pos-8-4 pos-7-4 dir-left)
    (move-dir pos-8-4 pos-8-3 dir-up)
    (move-dir pos-9-3 pos-8-3 dir-left)
    (move-dir pos-9-3 pos-10-3 dir-right)
    (move-dir pos-10-3 pos-9-3 dir-left)
    (move-dir pos-10-3 pos-11-3 dir-right)
    (move-dir pos-11-3 pos-10-3 dir-left)
    (move-dir pos-11-3 pos-12-3 dir-right)
    (move-dir pos-12-3 pos-11-3 dir-left)
    (at player-01 pos-6-3)
    (at player-02 pos-5-4)
    (at stone-01 pos-5-3)
    (at stone-02 pos-11-3)
    (big-at big-01 pos-7-3)
    (big-at big-01 pos-8-3)
    (clear pos-2-3)
    (clear pos-3-3)
    (clear pos-4-3)
    (clear pos-6-2)
    (clear pos-7-2)
    (clear pos-7-4)
    (clear pos-8-2)
    (clear pos-8-4)
    (clear pos-9-3)
    (clear pos-10-3)
    (clear pos-12-3))
  (:goal (and
    (at-goal stone-01)
    (at-goal stone-02)
    (big-at-goal big-01))))

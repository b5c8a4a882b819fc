# A tighter dense closure (E8: the paper gives no geometry): ring radius 15 m instead of 20 m, the same 32 slots and 3 + 3 open, so the gaps are 8.5 m wide instead of 12.3 m.
# Chosen by a rule fixed before measuring: the tightest of four candidates on which the nominal
# study's expert (replicate e0's optimal pair, 100 episodes, evaluation seed) still succeeds in
# most episodes (>= 80 %). Measured: nominal ring 100 %, this one 82 %, r 20 m with 48 slots
# (7.4 m gaps) 18 %, one open slot per side (4.8 m) 23 %.
tasks:
  dense_closure:
    rings:
      - centre: [85.0, 0.0]
        radius: 15.0
        slots: 32
        cylinder_radius: 1.5
        open_slots: [31, 0, 1, 15, 16, 17]
# Training never sees the dense closure (experts and runs train on the original task), so this
# variant shares the nominal study's training: its 10 seeds and 10 expert replicates, no seeds or
# replicates of its own (auvpaper.pipeline.derived.shared_training).

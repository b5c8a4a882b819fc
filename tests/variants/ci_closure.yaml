# CI: a tiny variant that changes evaluation only (a tighter dense-closure ring), so it shares the CI study's training.
tasks:
  dense_closure:
    rings:
      - centre: [85.0, 0.0]
        radius: 15.0
        slots: 32
        cylinder_radius: 1.5
        open_slots: [31, 0, 1, 15, 16, 17]

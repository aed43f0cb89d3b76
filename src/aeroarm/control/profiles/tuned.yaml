# placeholder, replaced by the tuning study
regularisation:
  damping_base_attitude: 1.0

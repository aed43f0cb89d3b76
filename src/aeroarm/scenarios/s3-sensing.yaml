# S3 (docs/simulation.md#bundled-scenarios): s2-tracking closed through the paper's sensors and estimators,
# integral on.
# RTK-GNSS (u-blox ZED-F9P: 10 Hz, 1-sigma 0.02 m, 0.05 m/s), 6-axis IMU (TDK ICM-42688-P, 200 Hz),
# 12-bit encoders, finite-difference joint velocities with a 20 ms low-pass; the velocity-aided attitude
# observer and the position/velocity complementary filter (docs/sensing.md, docs/estimation.md). Every field
# of `sensing` can be changed here or with --set (e.g. sensing.estimator.reference=gravity).
extends: s2-tracking
name: s3-sensing
sensing:
  enabled: true
  controller_input: estimate
  estimator:
    # Velocity-innovation gain 0.3 -> 0.1 (docs/estimation.md#gnss-velocity-bias): MATLAB's GNSS ground speed
    # is Rayleigh biased (+6 cm/s along track at 0.05 m/s accuracy), which drags the estimate during every move.
    # Measured on seeds 0-5 with the tuned profile: base RMSE x 17-27 mm -> 12-23 mm, attitude still 0.8-1.7 mrad.
    k_v: 0.1

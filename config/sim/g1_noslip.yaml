# The G1 without slip and with ideal joint encoders (tests, baselines); otherwise as g1.yaml.
include: g1.yaml
sim:
  slip:
    enabled: false
  encoders:
    sigma_deg: 0.0
    backlash_deg: 0.0
    resolution_deg: 0.0

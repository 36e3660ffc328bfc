"""Our PyTorch reference implementations of the models CogStereo-VK runs.

Written from docs/models.md, not copied from upstream. Their state_dict keys and
shapes are exactly those of the public checkpoints (weights/keys/), so real
checkpoints load with strict=True. fp32 throughout, for Debian's python3-torch 1.13.

  igev.py       IGEV-Stereo (MobileNetV2 features, GWC volume, hourglass, GRU loop)
  dav2.py       Depth-Anything-V2: DINOv2 ViT-S/B/L + DPT head, and its preprocessing
  cogstereo.py  Uncertainty Adapter, UG-SCA, LU-KSS and the assembled CogStereo model
"""

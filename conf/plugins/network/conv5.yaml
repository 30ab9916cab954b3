# 001 Fig. 9: conv3 plus 32 2×2 stride 1 twice, 256 ReLU, softmax over γ.
_target_: graspal.networks.conv.ConvNet
conv_layers: 5  # how many of 001 Fig. 9's five conv layers to stack (1, 3 or 5 in the papers)
input_height: 120  # H of the depth image z, px (001 §II-D: 160×120)
input_width: 160  # W of the depth image z, px
hidden: 256  # units of the ReLU layer after the trunk (001 §II-D)
dropout: 0.0  # p of the dropout layer after the hidden layer; 0: none (MEDO needs > 0)
depth_fill: 0.0  # metres put where depth is NaN (missing); 0 is what the Xtion reports
depth_min: 0.3  # depth is clipped to [depth_min, depth_max] m, then scaled to [0, 1]
depth_max: 1.6  # far end of the clip range, m (the workspace's floor lies within 0.4–1.5 m)
goal_offset: [0.34, 0.3, 0.3, 0.34, -0.3, 0.3, 10.0]
goal_scale: [0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 10.0]
head_offset: 0.0  # s' = (s − head_offset) / head_scale, s the head angle in rad
head_scale: 1.0  # rad per unit of s'

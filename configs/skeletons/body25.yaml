# OpenPose BODY_25 in its own order (keypoint k of pose_keypoints_2d is joint k), rooted at
# the nose (joint 0): neck below it, the mid-hip below the neck, feet below the ankles.
name: body25
joints:
  - {name: nose, group: other}
  - {name: neck, parent: nose, group: other}
  - {name: rsho, parent: neck, group: shoulder}
  - {name: relb, parent: rsho, group: elbow}
  - {name: rwri, parent: relb, group: wrist}
  - {name: lsho, parent: neck, group: shoulder}
  - {name: lelb, parent: lsho, group: elbow}
  - {name: lwri, parent: lelb, group: wrist}
  - {name: midhip, parent: neck, group: other}
  - {name: rhip, parent: midhip, group: hip}
  - {name: rkne, parent: rhip, group: knee}
  - {name: rank, parent: rkne, group: ankle}
  - {name: lhip, parent: midhip, group: hip}
  - {name: lkne, parent: lhip, group: knee}
  - {name: lank, parent: lkne, group: ankle}
  - {name: reye, parent: nose, group: other}
  - {name: leye, parent: nose, group: other}
  - {name: rear, parent: reye, group: other}
  - {name: lear, parent: leye, group: other}
  - {name: lbigtoe, parent: lank, group: other}
  - {name: lsmalltoe, parent: lank, group: other}
  - {name: lheel, parent: lank, group: other}
  - {name: rbigtoe, parent: rank, group: other}
  - {name: rsmalltoe, parent: rank, group: other}
  - {name: rheel, parent: rank, group: other}
imu_limbs:
  - {parent: rhip, child: rkne}
  - {parent: rkne, child: rank}
  - {parent: lhip, child: lkne}
  - {parent: lkne, child: lank}
  - {parent: lsho, child: lelb}
  - {parent: lelb, child: lwri}
  - {parent: rsho, child: relb}
  - {parent: relb, child: rwri}

# The 17 COCO keypoints (MMPose / RTMPose "coco", Pose2Sim's COCO_17) in their own order,
# so keypoint k of the detector is joint k. COCO has no pelvis or neck: the tree is rooted at
# the nose, the shoulders hang from it and each hip from its shoulder (torso sides as bones).
name: coco17
joints:
  - {name: nose, group: other}
  - {name: leye, parent: nose, group: other}
  - {name: reye, parent: nose, group: other}
  - {name: lear, parent: leye, group: other}
  - {name: rear, parent: reye, group: other}
  - {name: lsho, parent: nose, group: shoulder}
  - {name: rsho, parent: nose, group: shoulder}
  - {name: lelb, parent: lsho, group: elbow}
  - {name: relb, parent: rsho, group: elbow}
  - {name: lwri, parent: lelb, group: wrist}
  - {name: rwri, parent: relb, group: wrist}
  - {name: lhip, parent: lsho, group: hip}
  - {name: rhip, parent: rsho, group: hip}
  - {name: lkne, parent: lhip, group: knee}
  - {name: rkne, parent: rhip, group: knee}
  - {name: lank, parent: lkne, group: ankle}
  - {name: rank, parent: rkne, group: ankle}
imu_limbs:
  - {parent: rhip, child: rkne}
  - {parent: rkne, child: rank}
  - {parent: lhip, child: lkne}
  - {parent: lkne, child: lank}
  - {parent: lsho, child: lelb}
  - {parent: lelb, child: lwri}
  - {parent: rsho, child: relb}
  - {parent: relb, child: rwri}

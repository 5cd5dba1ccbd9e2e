# HALPE-26 (AlphaPose, RTMPose "body26", Pose2Sim's HALPE_26) in its own order: the 17 COCO
# keypoints, then head, neck, hip (pelvis) and the feet. Rooted at the nose (joint 0).
name: halpe26
joints:
  - {name: nose, group: other}
  - {name: leye, parent: nose, group: other}
  - {name: reye, parent: nose, group: other}
  - {name: lear, parent: leye, group: other}
  - {name: rear, parent: reye, group: other}
  - {name: lsho, parent: neck, group: shoulder}
  - {name: rsho, parent: neck, group: shoulder}
  - {name: lelb, parent: lsho, group: elbow}
  - {name: relb, parent: rsho, group: elbow}
  - {name: lwri, parent: lelb, group: wrist}
  - {name: rwri, parent: relb, group: wrist}
  - {name: lhip, parent: hip, group: hip}
  - {name: rhip, parent: hip, group: hip}
  - {name: lkne, parent: lhip, group: knee}
  - {name: rkne, parent: rhip, group: knee}
  - {name: lank, parent: lkne, group: ankle}
  - {name: rank, parent: rkne, group: ankle}
  - {name: head, parent: nose, group: other}
  - {name: neck, parent: nose, group: other}
  - {name: hip, parent: neck, group: other}
  - {name: lbigtoe, parent: lank, group: other}
  - {name: rbigtoe, parent: rank, group: other}
  - {name: lsmalltoe, parent: lank, group: other}
  - {name: rsmalltoe, parent: rank, group: other}
  - {name: lheel, parent: lank, group: other}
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

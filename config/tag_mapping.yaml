# Roof tag -> bot number for simple_localization (~tag_mapping_file; launch arg tag_mapping).
# Not loaded by default: without a file the node uses the same Duckietown convention
# (tag 399 + N is autobotN). Copy and edit this file for a lab whose tags differ; a file
# replaces the convention entirely. The 2019 text format (one 'tag:bot' per line, e.g.
# 425:26) is read too.
tags:
  400: 1
  401: 2
  402: 3
  403: 4
  404: 5
  405: 6
  406: 7
  407: 8
  408: 9
  409: 10
  410: 11
  411: 12
  412: 13
  413: 14
  414: 15
  415: 16
  416: 17
  417: 18
  418: 19
  419: 20
  420: 21
  421: 22
  422: 23
  423: 24
  424: 25
  425: 26
  426: 27
  427: 28
  428: 29
  429: 30
  430: 31
  431: 32
  432: 33
  433: 34
  434: 35
  435: 36
  436: 37
  437: 38
  438: 39
  439: 40

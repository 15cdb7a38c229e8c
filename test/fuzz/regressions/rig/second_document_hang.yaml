%Y0.6
   cx: %YAML:1.0
---
# A vAML:1.0
--R
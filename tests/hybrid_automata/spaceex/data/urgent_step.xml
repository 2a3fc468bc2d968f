<?xml version="1.0" encoding="UTF-8"?>
<!-- Test model (written for this project): a may-transition forced by the invariant x <= 1,
     an urgent location (flow false) left at once, a reset written as an equation. -->
<sspaceex xmlns="http://www-verimag.imag.fr/xml-namespaces/sspaceex" version="0.2" math="SpaceEx">
  <component id="step">
    <param name="x" type="real" local="false" d1="1" d2="1" dynamics="any" />
    <location id="1" name="rise">
      <invariant>x &lt;= 1</invariant>
      <flow>x' == 1</flow>
    </location>
    <location id="2" name="kick">
      <flow>false</flow>
    </location>
    <location id="3" name="fall">
      <invariant>x &gt;= 0</invariant>
      <flow>x' == -1</flow>
    </location>
    <transition source="1" target="2">
      <guard>x &gt;= 0.5</guard>
      <assignment>x := 5</assignment>
    </transition>
    <transition source="2" target="3">
      <assignment>x' == x - 1</assignment>
    </transition>
  </component>
</sspaceex>

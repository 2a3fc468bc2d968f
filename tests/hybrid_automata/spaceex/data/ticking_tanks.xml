<?xml version="1.0" encoding="UTF-8"?>
<!-- Test model (written for this project): a clock named t and two instances of one tank
     template with different rates, synchronised on the label tick. Closed form: ticks at
     t = 2, 4, 6, ...; each tank fills (h' = rate) then drains (h' = -rate) between ticks. -->
<sspaceex xmlns="http://www-verimag.imag.fr/xml-namespaces/sspaceex" version="0.2" math="SpaceEx">
  <component id="clock">
    <param name="t" type="real" local="false" d1="1" d2="1" dynamics="any" />
    <param name="period" type="real" local="false" d1="1" d2="1" dynamics="const" />
    <param name="tick" type="label" local="false" />
    <location id="1" name="run">
      <invariant>t &lt;= period</invariant>
      <flow>t' == 1</flow>
    </location>
    <transition source="1" target="1">
      <label>tick</label>
      <guard>t &gt;= period</guard>
      <assignment>t := 0</assignment>
    </transition>
  </component>
  <component id="tank">
    <param name="h" type="real" local="false" d1="1" d2="1" dynamics="any" />
    <param name="rate" type="real" local="false" d1="1" d2="1" dynamics="const" />
    <param name="tick" type="label" local="false" />
    <location id="1" name="fill">
      <flow>h' == rate</flow>
    </location>
    <location id="2" name="drain">
      <flow>h' == -rate</flow>
    </location>
    <transition source="1" target="2">
      <label>tick</label>
      <assignment>h' == h</assignment>
    </transition>
    <transition source="2" target="1">
      <label>tick</label>
    </transition>
  </component>
  <component id="plant">
    <param name="t" type="real" local="false" d1="1" d2="1" dynamics="any" controlled="true" />
    <param name="h1" type="real" local="false" d1="1" d2="1" dynamics="any" controlled="true" />
    <param name="h2" type="real" local="false" d1="1" d2="1" dynamics="any" controlled="true" />
    <param name="tick" type="label" local="false" />
    <bind component="clock" as="clk">
      <map key="t">t</map>
      <map key="period">2</map>
      <map key="tick">tick</map>
    </bind>
    <bind component="tank" as="a">
      <map key="h">h1</map>
      <map key="rate">1</map>
      <map key="tick">tick</map>
    </bind>
    <bind component="tank" as="b">
      <map key="h">h2</map>
      <map key="rate">0.5</map>
      <map key="tick">tick</map>
    </bind>
  </component>
</sspaceex>

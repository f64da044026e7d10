<?xml version="1.0" encoding="UTF-8"?>
<!--
  OASIS XML catalog for Traverse's offline schema tests: maps the OGC and W3C schema addresses
  that Traverse's documents and the stand-ins name to the minimal local stand-ins beside this file
  (written for the tests; they are not the OGC originals). Point XML_CATALOG_FILES at this file
  and run xmllint with its nonet and schema options.
-->
<catalog xmlns="urn:oasis:names:tc:entity:xmlns:xml:catalog">
  <uri name="http://schemas.opengis.net/gml/3.2.1/gml.xsd" uri="gml32.xsd"/>
  <uri name="http://schemas.opengis.net/gml/3.1.1/base/gml.xsd" uri="gml311.xsd"/>
  <uri name="http://schemas.opengis.net/gml/2.1.2/feature.xsd" uri="gml212.xsd"/>
  <uri name="http://schemas.opengis.net/wfs/2.0/wfs.xsd" uri="wfs20.xsd"/>
  <uri name="http://schemas.opengis.net/wfs/1.1.0/wfs.xsd" uri="wfs110.xsd"/>
  <uri name="http://schemas.opengis.net/wfs/1.0.0/WFS-basic.xsd" uri="wfs100.xsd"/>
  <uri name="http://www.w3.org/1999/xlink.xsd" uri="xlink.xsd"/>
  <uri name="http://schemas.opengis.net/xlink/1.0.0/xlinks.xsd" uri="xlink.xsd"/>
</catalog>

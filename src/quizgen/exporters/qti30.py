"""QTI 3.0 package: the QTI 2.1 writer with the 3.0 vocabulary and namespaces (a preset)."""

from __future__ import annotations

from quizgen.exporters.qti21 import QtiV2Exporter, V2Flavour
from quizgen.exporters.registry import register

QTI30 = V2Flavour(
    name="qti30",
    ns="http://www.imsglobal.org/xsd/imsqtiasi_v3p0",
    schema_location="http://www.imsglobal.org/xsd/imsqtiasi_v3p0 "
    "https://purl.imsglobal.org/spec/qti/v3p0/schema/xsd/imsqti_asiv3p0_v1p0.xsd",
    manifest_ns="http://www.imsglobal.org/xsd/qti/qtiv3p0/imscp_v1p1",
    item_type="imsqti_item_xmlv3p0",
    test_type="imsqti_test_xmlv3p0",
    schema_label="QTI Package",
    v3=True,
    manifest_schema_location="http://www.imsglobal.org/xsd/qti/qtiv3p0/imscp_v1p1 "
    "https://purl.imsglobal.org/spec/qti/v3p0/schema/xsd/imsqtiv3p0_imscpv1p2_v1p0.xsd",
)

EXPORTER = register(
    QtiV2Exporter(QTI30, "IMS QTI 3.0 package (qti- elements), one item per file, MathML math")
)

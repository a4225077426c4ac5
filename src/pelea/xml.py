"""Safe XML for PELEA (lxml): no entity expansion, no DTDs, nothing read from the network,
and errors that name the document and the line."""
from lxml import etree

PARSER = etree.XMLParser(resolve_entities=False, no_network=True, load_dtd=False,
                         dtd_validation=False, huge_tree=False, remove_comments=True)


class XmlError(ValueError):
    pass


def _check(tree, where):
    if tree.docinfo.internalDTD is not None or tree.docinfo.doctype:
        raise XmlError("%s: DOCTYPE declarations are not accepted" % where)
    return tree.getroot()


def parse_file(path):
    try:
        tree = etree.parse(str(path), PARSER)
    except OSError as e:
        raise XmlError("%s: cannot read: %s" % (path, e)) from None
    except etree.XMLSyntaxError as e:
        raise XmlError("%s:%s: malformed XML: %s" % (path, e.lineno, e.msg)) from None
    return _check(tree, path)


def parse_text(text, where="<message>"):
    data = text.encode("utf-8") if isinstance(text, str) else text
    try:
        root = etree.fromstring(data, PARSER)
    except etree.XMLSyntaxError as e:
        raise XmlError("%s:%s: malformed XML: %s" % (where, e.lineno, e.msg)) from None
    return _check(root.getroottree(), where)


def local(element):
    """The element's tag without its namespace."""
    return etree.QName(element).localname


def to_text(element):
    return etree.tostring(element, encoding="unicode")
